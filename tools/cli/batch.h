// `ratsim batch MANIFEST --out DIR`: many datasets from one manifest of scenarios x seeds x
// variants (fault settings as scenario overlays), exported locally on --jobs threads or emitted
// as GNU parallel / Slurm job lists like sweeps.
//
//   format: euroc                                   # tum | euroc | kitti | folder
//   scenarios: [ci/lab_short.yaml, ci/aerial_park_short.yaml]   # relative to the manifest
//   seeds: [1, 2, 3]
//   variants:                                       # name: overlay of scenario fields
//     clean: {}
//     drops30: {events: [{kind: frame_fault, target: dropped, value: 0.3}]}
//
// Each dataset DIR/datasets/<scenario>_s<seed>_<variant> comes with its effective scenario in
// DIR/scenarios/ (the export's README names it and the command that regenerates it).
#pragma once

#include <atomic>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace ratsim {

struct BatchOptions {
  std::filesystem::path manifest;
  int jobs = 0;       // local exports at once; 0: one per core
  std::string emit;   // "", "gnu-parallel" or "slurm"
  bool quiet = false;
  bool force = false;  // --out may replace a ratsim folder of another kind
  const std::atomic<bool>* stop = nullptr;
};

nlohmann::json RunBatch(const BatchOptions& options, const std::filesystem::path& out);

}  // namespace ratsim
