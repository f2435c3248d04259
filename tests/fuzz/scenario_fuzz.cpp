// Scenario YAML: ParseScenario, then EffectiveYaml of what it accepted (the saved scenario.yaml
// of every run), which must parse back.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "ratsim/scenarios/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  using namespace ratsim::scenarios;
  const std::string text(reinterpret_cast<const char*>(data), size);
  Scenario s;
  try {
    s = ParseScenario(text, "fuzz.yaml");
  } catch (const std::exception&) {
    return 0;  // rejected with a message: the contract
  }
  // An accepted scenario written out with every value must load again.
  ParseScenario(EffectiveYaml(s), "effective.yaml");
  return 0;
}
