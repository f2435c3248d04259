// A finished run folder read back (frames.csv, experience_map.json, metrics.json, summary.json and
// the rest), with every frame's class, so any run folder can be drawn and reported again later.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

namespace ratsim::plots {

// Frame classes of the Milford et al. 2011 error-recall rule (scenarios/evaluation.h), plus the coarse
// classes used when the exact ones cannot be had.
enum class Class : int8_t {
  kSkipped = 0,
  kTp,
  kFp,
  kTn,
  kFn,
  // Coarse: learnt; recalled (no truth); recalled within / beyond tolerance of where learnt.
  kLearnt,
  kRecalled,
  kRecalledNear,
  kRecalledFar
};
const char* ClassName(Class c);
cv::Scalar ClassColor(Class c);

struct Frame {
  int64_t frame = 0;
  double timestamp_s = 0;
  std::string image;
  bool corrupted = false;
  int template_id = -1;
  bool learnt = false;
  double score = NAN, threshold = NAN;
  int experience_id = -1;
  bool experience_created = false;
  double map_x_m = NAN, map_y_m = NAN;
  double gt_x_m = NAN, gt_y_m = NAN, gt_yaw_rad = NAN;  // NaN: no truth
  double recall_error_m = NAN;
  int lap = -1;              // -1: unknown
  std::string phase;         // scenario phase ("" without phases)
  bool scored = true;        // false: history only (a phase run first, not scored)
  std::string camera_fault;  // "" or "none": none
  int lights_on = -1;        // -1: unknown
  std::string events;
  Class cls = Class::kSkipped;
  bool has_truth() const { return std::isfinite(gt_x_m) && std::isfinite(gt_y_m); }
};

struct Experience {
  double x_m = 0, y_m = 0;
  int64_t created_frame = -1;  // frame that created it (from frames.csv), -1: unknown
};

struct Alignment {  // map -> truth similarity, as metrics.json writes it
  double scale = 1, angle_rad = 0, tx = 0, ty = 0;
  std::array<double, 2> Apply(double x, double y) const;
};

struct RunData {
  std::filesystem::path folder;
  std::vector<Frame> frames;
  bool has_truth = false, has_lap = false, has_lights = false, has_fault = false;
  bool has_phases = false;  // more than one phase
  // Where the per-frame classes came from: "frames.csv" (a class column), "frame_classes.csv"
  // (its er_class), "metrics.json", "recomputed" (the evaluation rerun on frames.csv, counts
  // checked against metrics.json), "tolerance" or "learnt/recalled" (coarse).
  std::string class_source;
  double tolerance_m = 5;  // recall tolerance (metrics.json config, else summary.json, else 5)
  std::vector<Experience> experiences;     // experience_map.json
  std::vector<std::pair<int, int>> links;  // (from, to)
  Alignment alignment;                     // identity without truth
  std::string alignment_source;            // "metrics.json", "fitted" or "none"
  int64_t loop_link_min_frames = 50;
  double link_tolerance_m = 0;                      // <= 0 unknown
  nlohmann::json summary, metrics, params, timing;  // null when the file is absent
  std::string scenario_yaml;                        // scenario.yaml, "" when absent
};

// Reads a run folder. frames.csv is required (InputError naming the file and line when it is
// missing or malformed); the other files are optional, malformed JSON is an InputError too.
RunData ReadRunFolder(const std::filesystem::path& folder);

}  // namespace ratsim::plots
