// Multi-sensor fusion (docs/fusion.md) in a run: the per-frame fusion outputs written to fusion.csv with a summary of the
// dark frames (fusion.json) that scenario bounds can check under `fusion.`.
#pragma once

#include <array>
#include <cstdint>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/run_folder.h"
#include "ratslam/pipeline.h"
#include "ratsim/scenarios/fusion_score.h"
#include "ratsim/sim/frame_source.h"

namespace ratsim {

// fusion.csv, one row per processed frame:
//   frame,timestamp_s,lap,lights_on,chi,
//   <sensor>_template,<sensor>_distance,<sensor>_familiar,<sensor>_r,<sensor>_weight (each sensor),
//   super_id,super_learnt,super_best_id,super_distance
// and, at Finish(), fusion.json: the runner's fusion measures (scenarios/fusion_score.h).
class FusionRecorder {
 public:
  FusionRecorder(const RunFolder& folder, const ratslam::FusionParams& params);

  void Add(const ratslam::FrameResult& r, long lap, bool lights_on);
  std::int64_t frames() const { return n_; }
  // Closes fusion.csv, writes `metrics` (RunResult::metrics.fusion) as fusion.json and returns it.
  nlohmann::json Finish(const scenarios::FusionMetrics& metrics);

 private:
  const RunFolder& folder_;
  std::vector<std::string> names_;
  std::ofstream csv_;
  std::int64_t n_ = 0;
};

}  // namespace ratsim
