// Featureless multi-sensor fusion with dynamic sensor weighting (the fusion paper),
// sensor-agnostic: any number of sensors, each a fixed-length vector of readings described by a
// SensorSpec. Nothing here knows what a camera or a laser is; the helpers at the end only shape
// such data into reading vectors. Equations, choices and their reasons: docs/fusion.md.
//
// Each frame:
//  1. every reading is divided by its sensor's max_reading, clamped to [0, 1] and quantised to
//     1/255 steps;
//  2. per sensor i, the nearest template older than sigma frames by mean absolute difference d_i;
//     familiar m_i = d_i < sthresh_i; recognition rate r_i <- k1 r_i + (1 - k1) m_i;
//  3. chi = 1 when a strict majority of sensors has r_i > 0.5;
//  4. coherence c(i,j) <- k2 c(i,j) + (1 - k2) m_i m_j d(i,j) v(i,j), with d(i,j) = 1 when the
//     experiences linked to the two matched templates lie within dthresh on the map and
//     v(i,j) = 1 when sensor i's template cross-referenced from j's match differs from i's own
//     match by less than srecall;
//  5. weight w_i <- k3 w_i + (1 - k3) (chi cbar_i / max_k cbar_k + 1 - chi), cbar_i the mean of
//     c(i,j) over j != i (all 1 without a usable consensus, see FusionParams::min_coherence);
//  6. super template: D_j = sum_x w_x |p_x - p^j_x| / sum_x w_x over the concatenated readings;
//     the nearest is recalled when D <= S, else the frame is learnt as a new super template;
//  7. sensor templates are learnt: all sensors every learn_interval_frames frames (the paper), or
//     each sensor only when novel (novelty_learning), and linked to an experience by LinkLearnt.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "ratslam/params.h"
#include "ratslam/serialization.h"

namespace ratslam {

// Readings by sensor name, in the sensor's own units (normalised by SensorSpec::max_reading).
using SensorReadings = std::map<std::string, std::vector<float>>;

// Map position of an experience: false when there is none.
using ExperiencePosition = std::function<bool(int experience_id, double* x_m, double* y_m)>;

struct SensorMatch {
  int template_id = -1;  // nearest template older than sigma frames; -1 when there is none
  double distance = std::numeric_limits<double>::quiet_NaN();  // d to it, [0, 1]
  bool familiar = false;   // m: distance < sthresh
  double recognition = 0;  // r after this frame
  double weight = 1;       // w after this frame
  int learnt_id = -1;      // template learnt from this frame's reading, -1 when none
};

struct FusionResult {
  std::vector<SensorMatch> sensors;  // in FusionParams::sensors order
  bool majority_familiar = false;    // chi
  std::vector<double> coherence;     // c(i,j) after this frame, row-major N x N (diagonal 0)
  int super_id = -1;                 // recalled or learnt super template: the local view cell
  bool super_learnt = false;
  int super_best_id = -1;            // nearest super template, also when a new one was learnt
  double super_distance = std::numeric_limits<double>::quiet_NaN();  // D of super_best_id
};

struct SuperMatch {
  int id = -1;  // nearest super template, -1 when there are none
  double distance = std::numeric_limits<double>::infinity();
};

class Fusion {
 public:
  // Throws std::invalid_argument naming the field (see Validate(FusionParams)).
  explicit Fusion(const FusionParams& params);

  // One frame. Every sensor of the params must be present with exactly its length of finite
  // values, and no other; else std::invalid_argument naming the sensor. `position` gives the
  // map position of the experiences linked to templates (coherence); it may be empty, then no
  // two sensors ever agree spatially.
  FusionResult Process(const SensorReadings& readings, const ExperiencePosition& position);

  // Links the sensor templates learnt by the last Process() to an experience (the one active
  // after that frame); templates stay unlinked (never spatially coherent) until then.
  void LinkLearnt(int experience_id);

  // The super template step without side effects: nearest super template under the given weights
  // (one per sensor, >= 0, at least one > 0).
  SuperMatch MatchSuper(const SensorReadings& readings, const std::vector<double>& weights) const;

  const FusionParams& params() const { return params_; }
  int sensor_count() const { return static_cast<int>(sensors_.size()); }
  int templates(int sensor) const { return sensors_.at(sensor).count; }  // per-sensor templates
  int super_templates() const { return super_count_; }
  int64_t frames() const { return frame_; }
  const std::vector<double>& weights() const { return weights_; }
  const std::vector<double>& recognition() const { return recognition_; }
  // Experience linked to a sensor template (-1 while unlinked).
  int template_experience(int sensor, int id) const { return sensors_.at(sensor).experience.at(id); }
  int64_t template_frame(int sensor, int id) const { return sensors_.at(sensor).learnt_frame.at(id); }
  int64_t super_frame(int id) const { return super_frame_.at(id); }
  // The template of sensor `other` that stood for the same moment as template `id` of `sensor`
  // (what v(i,j) compares against); -1 when there was none.
  int cross_index(int sensor, int id, int other) const {
    return sensors_.at(sensor).cross.at(static_cast<size_t>(id) * sensors_.size() + other);
  }
  // A template's values as stored (normalised and quantised), [0, 1].
  std::vector<float> template_values(int sensor, int id) const;

  void Save(BinaryWriter& w) const;
  void Load(BinaryReader& r);

 private:
  struct Store {
    int length = 0, block_bytes = 0;
    int count = 0;
    std::vector<uint8_t> blocks;       // count blocks of block_bytes
    std::vector<int64_t> learnt_frame; // increasing
    std::vector<int32_t> experience;   // linked experience, -1 while unlinked
    // Cross index: for template t, the template each sensor k stood for when t was learnt
    // (cross[t * N + k]). With fixed-rate learning it is t itself for every k.
    std::vector<int32_t> cross;
  };

  // Normalised, quantised and padded readings of every sensor, in a super template's layout.
  std::vector<uint8_t> Quantise(const SensorReadings& readings) const;
  const uint8_t* Block(int sensor, int id) const;
  // d(i,j) * v(i,j) for two familiar sensors.
  double Agreement(int i, int j, const std::vector<int>& matched,
                   const ExperiencePosition& position) const;
  SuperMatch MatchSuperQuantised(const std::vector<uint8_t>& frame, const std::vector<double>& weights) const;
  double Distance(int sensor, uint32_t sad) const { return sad / (255.0 * sensors_[sensor].length); }

  FusionParams params_;
  std::vector<Store> sensors_;
  std::vector<int> offsets_;  // byte offset of each sensor's block in a super template
  int super_bytes_ = 0;
  std::vector<uint8_t> super_;  // super_count_ blocks of super_bytes_
  std::vector<int64_t> super_frame_;
  int super_count_ = 0;
  std::vector<double> recognition_, weights_, coherence_;
  std::vector<int> pending_;  // per sensor, template learnt by the last Process, -1 when none
  int64_t frame_ = 0;
  mutable std::vector<int> order_;  // 0, 1, 2, ... for the block-scanning SAD kernel
};

// Camera image (8-bit grey, BGR or BGRA, any size) -> cols x rows grey levels 0-255, row-major,
// by area averaging (pair with max_reading 255). Throws std::invalid_argument on an empty or
// unsupported image.
std::vector<float> ImageReading(const cv::Mat& image, int cols = 12, int rows = 9);
// Metric depth image (CV_32F or CV_64F, metres) -> cols x rows depths in metres by area
// averaging. Readings that are not a range (0 = no return, negative, non-finite) and readings
// beyond max_range_m become max_range_m first, as out of range (pair with max_reading =
// max_range_m).
std::vector<float> DepthReading(const cv::Mat& depth_m, double max_range_m, int cols = 12,
                                int rows = 9);
// Range scan or sonar ring, metres -> one value per beam; beams flagged in no_return (if given),
// non-finite or beyond max_range_m become max_range_m, negative ones 0.
std::vector<float> RangeReading(const std::vector<double>& ranges_m, double max_range_m,
                                const std::vector<uint8_t>& no_return = {});
// What fusion compares: reading / max_reading clamped to [0, 1], in 1/255 steps.
std::vector<float> NormalisedReading(const std::vector<float>& reading, const SensorSpec& spec);

}  // namespace ratslam
