// Figures of a finished run, read back from its run folder (frames.csv, experience_map.json,
// metrics.json, summary.json), so any run folder can be drawn again later; and the figures of a
// threshold sweep (trials.csv). Drawn with OpenCV only, through a small chart helper.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace ratsim::plots {

// Colours (BGR) shared by every figure.
namespace color {
const cv::Scalar kBlack(0, 0, 0), kGrey(150, 150, 150), kLightGrey(215, 215, 215);
const cv::Scalar kBlue(180, 119, 31), kOrange(14, 127, 255), kGreen(44, 160, 44);
const cv::Scalar kRed(40, 39, 214), kPurple(189, 103, 148), kBrown(75, 86, 140);
// Frame classes: TP green, FP red, TN blue, FN orange, skipped grey.
const cv::Scalar kTp = kGreen, kFp = kRed, kTn = kBlue, kFn = kOrange, kSkipped = kLightGrey;
}  // namespace color
// The i-th colour of a fixed palette (cycles), for one curve per group.
cv::Scalar PaletteColor(size_t i);

// Round tick positions covering [lo, hi]: steps of 1, 2 or 5 x 10^k, about `target` of them.
std::vector<double> NiceTicks(double lo, double hi, int target = 6);
// A tick label with no more decimals than the step needs ("0.25", "1000", "-3").
std::string TickLabel(double v, double step);

// A chart drawn into a rectangle of a canvas: axes with round ticks and a light grid, axis
// labels, a title, curves and a legend. Data is clipped to the plot area.
class Chart {
 public:
  struct Options {
    std::string title, x_label, y_label;
    bool equal_aspect = false;  // one metre is as long on x as on y (maps)
    bool grid = true;
    int left_px = 0;      // room left of the plot; 0: enough for ticks and the y label
    bool y_ticks = true;  // false: no y ticks or tick labels (strips of rows)
  };
  Chart(cv::Mat& canvas, cv::Rect area, Options options);

  // Data ranges; a degenerate range is widened. With equal_aspect the shorter one grows.
  void SetRange(double x0, double x1, double y0, double y1);
  // The range covering every finite point of the sets (plus a margin of `pad` of the span).
  void FitRange(const std::vector<const std::vector<double>*>& xs,
                const std::vector<const std::vector<double>*>& ys, double pad = 0.03);
  double x0() const { return x0_; }
  double x1() const { return x1_; }
  double y0() const { return y0_; }
  double y1() const { return y1_; }
  // The plot area (inside the axes) in canvas pixels.
  cv::Rect plot_area() const { return plot_; }
  // Canvas pixel of a data point (not clipped).
  cv::Point ToPx(double x, double y) const;

  // Frame, grid, ticks, labels and title. Call after the range is set, before the data.
  void DrawAxes();
  // A polyline through the finite points; NaN breaks it.
  void Line(const std::vector<double>& x, const std::vector<double>& y, const cv::Scalar& c,
            int thickness_px = 2);
  // A step line: y holds from each x to the next.
  void Steps(const std::vector<double>& x, const std::vector<double>& y, const cv::Scalar& c,
             int thickness_px = 2);
  void Dots(const std::vector<double>& x, const std::vector<double>& y, const cv::Scalar& c,
            int radius_px = 2);
  void Segment(double xa, double ya, double xb, double yb, const cv::Scalar& c,
               int thickness_px = 1);
  void Marker(double x, double y, const cv::Scalar& c, int size_px = 6, bool cross = false);
  // A horizontal reference line across the plot, labelled at its right end.
  void HLine(double y, const cv::Scalar& c, const std::string& label, int thickness_px = 1);
  void VLine(double x, const cv::Scalar& c, int thickness_px = 1);
  // A text next to a data point where it overlaps no earlier label and no drawn curve (with
  // `force`, curves may be covered); returns whether it was drawn.
  bool Label(double x, double y, const std::string& text, const cv::Scalar& c, bool force = false);

  struct LegendEntry {
    std::string name;
    cv::Scalar color;
    bool dot = false;  // a dot swatch instead of a line
  };
  // In the plot corner with the fewest drawn points under it.
  void Legend(const std::vector<LegendEntry>& entries);

 private:
  cv::Mat& canvas_;
  cv::Rect area_, plot_;
  Options o_;
  double x0_ = 0, x1_ = 1, y0_ = 0, y1_ = 1;
  std::vector<cv::Point> drawn_;  // sample of drawn pixels, for legend placement
  std::vector<cv::Rect> labels_;  // placed labels, for Label()'s overlap test
  void Remember(cv::Point p);
};

// A white canvas.
cv::Mat Canvas(int width_px, int height_px);
// Writes a PNG, creating the folder; throws std::runtime_error naming the file on failure.
void WritePng(const cv::Mat& image, const std::filesystem::path& png);
// Text centred at the top of the canvas.
void CanvasTitle(cv::Mat& canvas, const std::string& text, int y_px = 24);

// ---- A run folder, read back ----

// Frame classes of the Milford et al. 2011 error-recall rule (scenarios/evaluation.h), plus the
// coarse classes used when the exact ones cannot be had.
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

// Writes the run's figures into out_dir and returns their paths (in page order):
// trajectory.png, templates.png, recall_error.png, template_graph.png (the latter two only with
// ground truth), fusion_weights.png and fusion_super_templates.png (runs with fusion: sensor
// weights and the super template graph per frame from fusion.csv).
std::vector<std::filesystem::path> WriteRunPlots(const RunData& run,
                                                 const std::filesystem::path& out_dir);

// ---- A sweep of trials ----

// One row of trials.csv: label,group,td,precision,recall,mean_error_m,template_radius_m
// (empty or "nan" fields are NaN).
struct Trial {
  std::string label, group;
  double td = NAN, precision = NAN, recall = NAN, mean_error_m = NAN, template_radius_m = NAN;
};
// Throws InputError naming the file and line when it is missing or malformed.
std::vector<Trial> ReadTrials(const std::filesystem::path& trials_csv);
// sweep_precision_recall.png (Milford & Wyeth 2010, Fig. 7/11), sweep_error_recall.png (Milford et
// al. 2011, Fig. 6) and sweep_radius_recall.png (Milford et al. 2011, Fig. 7): one curve per group
// in order of increasing td. Returns the paths.
std::vector<std::filesystem::path> WriteSweepPlots(const std::filesystem::path& trials_csv,
                                                   const std::filesystem::path& out_dir);

}  // namespace ratsim::plots
