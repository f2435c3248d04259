// `ratsim run`: a world simulated live, its frames fed to the RatSLAM pipeline as they are
// produced, the results written like a replay's plus the simulator's ground truth, faults and
// light state per frame.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/run_folder.h"

namespace ratsim {

struct RunOptions {
  std::string world = "park";  // the built-in default: seed 000's quadrotor over the park
  std::uint64_t seed = 1;
  std::string variant;
  double duration_s = 180;     // simulated flight / drive after the vehicle is under way
  std::string camera;          // camera the templates and VO use; "": the setup's first
  bool wheel_odometry = false; // feed the simulator's odometry instead of visual odometry
  std::string preset;          // "": aerial for park, road for suburb, aerial otherwise
  std::vector<std::string> overrides;  // group.field=value
  double tolerance_m = -1;     // recall tolerance; < 0: the world's place tolerance
  long long max_frames = -1;
  bool quiet = false;
  std::string command_line;
  // Set from outside (Ctrl-C) to stop after the current frame; what was done is written.
  const std::atomic<bool>* stop = nullptr;
};

nlohmann::json RunLive(const RunOptions& options, const RunFolder& folder);

}  // namespace ratsim
