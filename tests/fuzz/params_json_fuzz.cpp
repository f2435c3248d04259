// Parameters: the input is a --params JSON file, then --set assignments, one per line after a
// line "--set" (e.g. templates.subframe_px=24). Accepted parameters must build a Pipeline.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "ratslam/io/params_json.h"
#include "ratslam/params.h"
#include "ratslam/pipeline.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const size_t split = text.find("\n--set\n");
  const std::string json_text = text.substr(0, split);
  ratslam::PipelineParams params;
  try {
    const nlohmann::json j = nlohmann::json::parse(json_text);
    ratslam::ApplyJson(j, &params, "fuzz.json");
  } catch (const std::exception&) {
  }
  if (split != std::string::npos) {
    std::istringstream lines(text.substr(split + 7));
    for (std::string line; std::getline(lines, line);) {
      try {
        ratslam::ApplyOverride(line, &params);
      } catch (const std::exception&) {
      }
    }
  }
  // Whatever was accepted prints and saves, the saved JSON loads back, and a pipeline runs on it.
  (void)ratslam::ToText(params);
  ratslam::PipelineParams again;
  ratslam::ApplyJson(ratslam::ToJson(params), &again, "saved.json");
  ratslam::Pipeline pipeline(params);
  return 0;
}
