// `ratsim export SOURCE --format tum|euroc|kitti|folder --out OUT`: a dataset in a format other
// SLAM systems read, from a recording folder (`ratsim record`) or a scenario simulated live.
#pragma once

#include <atomic>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace ratsim {

struct ExportCommandOptions {
  std::filesystem::path source;  // recording folder or scenario file; "": the built-in default
  std::string format = "tum";
  std::filesystem::path out;
  std::vector<std::string> cameras;  // "": the format's choice
  bool quiet = false;
  bool force = false;  // --out may replace a ratsim folder of another kind
  std::string command_line;
  const std::atomic<bool>* stop = nullptr;
};

nlohmann::json RunExport(const ExportCommandOptions& options);

}  // namespace ratsim
