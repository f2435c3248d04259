// Multi-sensor fusion scored (docs/fusion.md): per sensor, the mean weight in the light and in
// the dark; for dark frames, the recall of super templates learnt in the light; and whether the
// dark frames ran on the lit frames' map ("one map, not two"). The runner fills
// Metrics::fusion with it for RatSLAM with fusion; bounds check it as fusion.*, and the CLI
// writes it as fusion.json.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "ratslam/experience_map.h"
#include "ratslam/pipeline.h"

namespace ratsim::scenarios {

struct FusionLighting {
  std::int64_t frames = 0;  // scored frames in this light
  std::vector<std::pair<std::string, double>> mean_weight;  // per sensor; NaN without frames
};

struct FusionMetrics {
  double tolerance_m = 0;
  std::int64_t frames = 0;  // every frame fused, scored or not
  FusionLighting lit, dark;
  // Of the scored dark frames (NaN without): recalling a lit-frame super template learnt within
  // tolerance_m of where the vehicle is; recalling any lit-frame super template; on an
  // experience created in the light.
  double dark_recall = 0, dark_recall_any = 0, dark_on_lit_experience = 0;
  // Map links joining an experience created lit and one created dark, and how many join places
  // truly within tolerance_m of each other (where both were created).
  std::int64_t cross_links = 0, cross_links_correct = 0;
  double cross_correct_share = 0;  // NaN without cross links
  std::int64_t super_templates = 0, super_templates_lit = 0;
};

// fusion.json (NaN as null).
nlohmann::json ToJson(const FusionMetrics& metrics);

// The tally behind FusionMetrics, frame by frame.
class FusionScore {
 public:
  FusionScore(const ratslam::FusionParams& params, double tolerance_m);
  void Add(const ratslam::FrameResult& r, bool lights_on, bool scored,
           const std::optional<std::array<double, 2>>& truth_xy);
  FusionMetrics Finish(const std::vector<ratslam::Link>& links) const;

 private:
  struct Tally {
    std::int64_t frames = 0, recalled_lit = 0, recalled_lit_near = 0, on_lit_experience = 0;
    std::vector<double> weight_sum;
  };
  FusionLighting Part(const Tally& t) const;

  std::vector<std::string> names_;
  double tolerance_m_;
  // Per super template and per experience: where and whether in the light it was made
  // (x, y, lit 1/0; x, y NaN without truth).
  std::map<int, std::array<double, 3>> learnt_, experiences_;
  Tally lit_, dark_;
  std::int64_t n_ = 0;
};

}  // namespace ratsim::scenarios
