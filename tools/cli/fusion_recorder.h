// Multi-sensor fusion (seed 002, docs/fusion.md) in a run: the simulator's sensors shaped into
// fusion readings, and the per-frame fusion outputs written to fusion.csv with a summary of the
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

#include "cli/run_folder.h"
#include "ratslam/pipeline.h"
#include "ratsim/sim/frame_source.h"

namespace ratsim {

// A reading for every sensor of `params.sensors`, by name, from one frame. A sensor name means:
//  - a range sensor of the frame ("laser", "sonar"): its ranges (RangeReading);
//  - a camera: its depth image when it has one (DepthReading), else its image (ImageReading);
//  - "<camera>_depth" / "<camera>_image": that camera's depth / image explicitly;
//  - "camera", when no camera has that name: the image of camera `slam_camera` (the SLAM camera).
// Whether a camera has depth and its image size come from `info`. So Seed002Sensors() reads
// the Kinect's depth as "kinect" and its colour image as "camera".
// Images are averaged to the cols x rows grid with cols * rows = length closest to the image's
// aspect ratio. What delivered nothing reads as nothing: a silent range sensor as out of range on
// every beam, a dropped camera as black and out of range; fusion then finds it unfamiliar.
// Throws InputError naming the sensor when the frame has no such sensor or the length does not fit.
ratslam::SensorReadings FusionReadings(const sim::SensorFrame& frame, const sim::StreamInfo& info,
                                       const ratslam::FusionParams& params, size_t slam_camera);

// The cols x rows grid (cols * rows == length) whose aspect is closest to width / height; throws
// InputError naming `sensor` when length is not positive.
std::pair<int, int> ReadingGrid(int length, int width_px, int height_px, const std::string& sensor);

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
  struct Tally {
    std::int64_t frames = 0, recalled_lit = 0, recalled_lit_near = 0, on_lit_experience = 0;
    std::vector<double> weight_sum;
  };

  const RunFolder& folder_;
  std::vector<std::string> names_;
  double tolerance_m_;
  std::ofstream csv_;
  // Per super template: where and whether in the light it was learnt.
  std::map<int, std::array<double, 3>> learnt_;  // x, y, lit (1/0); x, y NaN without truth
  // Per experience: where and whether in the light it was created.
  std::map<int, std::array<double, 3>> experiences_;
  Tally lit_, dark_;
  std::int64_t n_ = 0;
};

}  // namespace ratsim
