// `ratsim record [SCENARIO]`: the whole sensor stream of a scenario (every camera, depth, laser,
// sonar, odometry, IMU, ground truth, light and fault state) stored so that
// `ratsim run --replay DIR` gives the same results as the live run without the simulator.
//
// A recording folder holds scenario.yaml (effective), frames.rlog (sim/frame_log.h) and, for a
// scenario with `after`, after.yaml and after.rlog; recording.json has counts and sizes.
#pragma once

#include <atomic>
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "common/run_folder.h"

namespace ratsim {

struct RecordOptions {
  std::filesystem::path scenario;  // "": the built-in default
  std::string world;               // without a scenario file: that world's defaults
  std::optional<std::uint64_t> seed;
  std::optional<double> duration_s;
  bool quiet = false;
  std::string command_line;
  const std::atomic<bool>* stop = nullptr;
};

nlohmann::json RecordScenario(const RecordOptions& options, const RunFolder& folder);

}  // namespace ratsim
