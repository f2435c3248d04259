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
// and, at Finish(), fusion.json: for lit and dark frames the mean weight of each sensor, and for
// dark frames the recall against templates learnt in the light ("dark.recall": share of scored
// dark frames recalling a lit-frame super template learnt within tolerance_m of where the vehicle
// is; "dark.recall_any": recalling any lit-frame super template).
class FusionRecorder {
 public:
  FusionRecorder(const RunFolder& folder, const ratslam::FusionParams& params, double tolerance_m);

  void Add(const ratslam::FrameResult& r, long lap, bool lights_on, bool scored,
           const std::optional<std::array<double, 2>>& truth_xy);
  std::int64_t frames() const { return n_; }
  // Closes fusion.csv, writes fusion.json and returns its contents. With the experience map's
  // links it also says whether the dark frames ran on the lit frames' map ("one map, not two"):
  //  - "dark.on_lit_experience": share of scored dark frames whose experience was created lit;
  //  - "cross_lighting": map links joining an experience created lit and one created dark, and
  //    how many join places truly within tolerance_m of each other (where both were created).
  nlohmann::json Finish(const std::vector<ratslam::Link>& links = {});

 private:
  const RunFolder& folder_;
  std::vector<std::string> names_;
  std::ofstream csv_;
  scenarios::FusionScore score_;  // fusion.json's measures (scenarios/fusion_score.h)
  std::int64_t n_ = 0;
};

}  // namespace ratsim
