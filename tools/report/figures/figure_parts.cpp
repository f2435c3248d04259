// Pieces several run figures share: lap and phase marks, class legends, counts.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>
#include <opencv2/imgproc.hpp>

#include "report/figures/figures.h"

namespace ratsim::plots {

namespace fs = std::filesystem;

std::string Percent(double v) {
  return std::isfinite(v) ? fmt::format("{:.1f} %", 100 * v) : "n/a";
}

// Frames where a lap begins (after the first).
std::vector<std::pair<double, int>> LapStarts(const RunData& run) {
  std::vector<std::pair<double, int>> out;
  for (size_t i = 1; i < run.frames.size(); ++i) {
    if (run.frames[i].lap >= 0 && run.frames[i].lap != run.frames[i - 1].lap) {
      out.emplace_back(double(run.frames[i].frame), run.frames[i].lap);
    }
  }
  return out;
}

// Lap starts as grey lines, phase starts (a scenario run after another) as dark ones.
void DrawLaps(Chart& c, const RunData& run, bool labels) {
  for (size_t i = 1; i < run.frames.size(); ++i) {
    if (run.frames[i].phase == run.frames[i - 1].phase) continue;
    c.VLine(double(run.frames[i].frame), color::kBlack, 2);
    if (labels)
      c.Label(double(run.frames[i].frame), c.y1(), run.frames[i].phase, color::kBlack,
              /*force=*/true);
  }
  for (const auto& [x, lap] : LapStarts(run)) {
    c.VLine(x, color::kGrey, 1);
    if (labels) c.Label(x, c.y1(), fmt::format("lap {}", lap), color::kGrey, /*force=*/true);
  }
}

// Fault kinds get palette colours other than the four class colours.
cv::Scalar FaultColor(size_t k) { return PaletteColor(4 + k % 5); }

// Dots large enough to see in short runs, small enough not to merge in long ones.
int DotRadius(size_t n) { return n < 300 ? 3 : 2; }

std::string Frames(size_t n) { return fmt::format("{} frame{}", n, n == 1 ? "" : "s"); }

// The classes a run's frames use, in legend order.
std::vector<Class> ClassesInUse(const RunData& run) {
  const bool exact = run.class_source == "frames.csv" || run.class_source == "frame_classes.csv" ||
                     run.class_source == "metrics.json" || run.class_source == "recomputed";
  if (exact) return {Class::kTn, Class::kFn, Class::kTp, Class::kFp};
  if (run.has_truth) return {Class::kLearnt, Class::kRecalledNear, Class::kRecalledFar};
  return {Class::kLearnt, Class::kRecalled};
}

std::string ClassLegend(Class c, double tolerance_m) {
  switch (c) {
    case Class::kTn:
      return "TN: learnt, new place";
    case Class::kFn:
      return "FN: learnt, place seen before";
    case Class::kTp:
      return fmt::format("TP: recalled within {:g} m", tolerance_m);
    case Class::kFp:
      return fmt::format("FP: recalled beyond {:g} m", tolerance_m);
    case Class::kRecalledNear:
      return fmt::format("recalled within {:g} m", tolerance_m);
    case Class::kRecalledFar:
      return fmt::format("recalled beyond {:g} m", tolerance_m);
    default:
      return ClassName(c);
  }
}

std::string ClassSourceNote(const RunData& run) {
  if (run.class_source == "frames.csv") return "classes from frames.csv";
  if (run.class_source == "frame_classes.csv") return "Milford et al. 2011 classes from frame_classes.csv";
  if (run.class_source == "metrics.json") return "classes from metrics.json";
  if (run.class_source == "recomputed")
    return "Milford et al. 2011 classes recomputed from frames.csv, counts as in metrics.json";
  if (run.class_source == "tolerance")
    return "exact classes unavailable: recall error vs tolerance";
  return "no ground truth";
}

size_t Count(const RunData& run, Class c) {
  return static_cast<size_t>(std::count_if(run.frames.begin(), run.frames.end(),
                                           [&](const Frame& f) { return f.cls == c; }));
}

// Where each template was first learnt (truth position), by template id.
std::map<int, std::array<double, 2>> LearntAt(const RunData& run) {
  std::map<int, std::array<double, 2>> out;
  for (const auto& f : run.frames) {
    if (f.learnt && !f.corrupted && f.template_id >= 0 && f.has_truth() &&
        !out.count(f.template_id)) {
      out[f.template_id] = {f.gt_x_m, f.gt_y_m};
    }
  }
  return out;
}

void TruthPath(const RunData& run, std::vector<double>& x, std::vector<double>& y) {
  for (const auto& f : run.frames) {
    x.push_back(f.has_truth() ? f.gt_x_m : NAN);
    y.push_back(f.has_truth() ? f.gt_y_m : NAN);
  }
}

}  // namespace ratsim::plots
