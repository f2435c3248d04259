// `ratsim run [SCENARIO]`: a scenario simulated live (or a recording of one replayed), its frames
// fed to the RatSLAM pipeline as they come, the results written like a replay's plus the
// effective scenario, the simulator's ground truth, faults and light state per frame, and the
// scenario's pass bounds checked.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/run_folder.h"
#include "ratsim/scenarios/runner.h"
#include "ratsim/scenarios/scenario.h"
#include "ratsim/scenarios/system.h"

namespace ratsim {

struct RunOptions {
  std::filesystem::path scenario;  // "": the built-in default (or --world's defaults)
  std::filesystem::path replay;    // a recording folder (`ratsim record`) instead of simulating
  std::string world;               // without a scenario file: that world's defaults
  std::optional<std::uint64_t> seed;   // overrides random_seed
  std::optional<double> duration_s;    // overrides run.duration_s (and clears run.laps)
  std::string camera;                  // overrides slam.camera
  bool wheel_odometry = false;         // slam.odometry = wheel
  std::vector<std::string> overrides;  // slam parameters, group.field=value
  long long max_frames = -1;
  bool quiet = false;
  std::string command_line;
  // Set from outside (Ctrl-C) to stop after the current frame; what was done is written.
  const std::atomic<bool>* stop = nullptr;
  bool profile = false;  // profile.csv: wall and CPU time and resident memory per frame
  bool mcap = false;     // run.mcap: sensors and the system's outputs (cli/mcap_recorder.h)
  std::string system = "ratslam";  // built-in system under test: "ratslam" or "seqslam"
  int prefetch_frames = 0;  // frames simulated ahead while the system works (0: none; same outputs)
};

// The scenario the options describe (file or built-in, with the command line's overrides).
// Throws InputError.
scenarios::Scenario ResolveScenario(const RunOptions& options);

// Returns the summary; summary["bounds_pass"] says whether every bound of the scenario held.
// `system`: the system under test (a Python object's adapter, say); nullptr: options.system's
// built-in. `result`, when given, receives the runner's typed result.
nlohmann::json RunLive(const RunOptions& options, const RunFolder& folder,
                       scenarios::SystemUnderTest* system = nullptr, scenarios::RunResult* result = nullptr);

}  // namespace ratsim
