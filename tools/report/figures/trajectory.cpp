// Figure 1, trajectory.png.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>
#include <opencv2/imgproc.hpp>

#include "ratsim/geometry/angles.h"
#include "report/figures/figures.h"

namespace ratsim::plots {

namespace fs = std::filesystem;

using ratsim::geometry::kPi;

// 1. Ground truth with the aligned experience map and its loop closures.
cv::Mat TrajectoryFigure(const RunData& run) {
  cv::Mat img = Canvas(1000, 1000);
  std::vector<double> tx, ty, ex, ey;
  TruthPath(run, tx, ty);
  for (const auto& e : run.experiences) {
    const auto p = run.alignment.Apply(e.x_m, e.y_m);
    ex.push_back(p[0]), ey.push_back(p[1]);
  }
  std::string title =
      run.has_truth ? "ground truth and experience map" : "experience map (no ground truth)";
  if (run.alignment_source != "none") {
    title += fmt::format(", map aligned ({}: scale {:.3f}, rotation {:.1f} deg)",
                         run.alignment_source == "metrics.json" ? "metrics.json" : "fitted",
                         run.alignment.scale, run.alignment.angle_rad * 180 / kPi);
  }
  Chart c(img, {0, 0, 1000, 1000}, {title, "x (m)", "y (m)", /*equal_aspect=*/true});
  c.FitRange({&tx, &ex}, {&ty, &ey}, 0.04);
  c.DrawAxes();
  if (run.has_truth) c.Line(tx, ty, cv::Scalar(200, 200, 200), 5);
  // Truth places of the experiences, for judging loop-closure links.
  std::map<int64_t, const Frame*> by_frame;
  for (const auto& f : run.frames) by_frame[f.frame] = &f;
  auto truth_of = [&](int e) -> const Frame* {
    auto it = by_frame.find(run.experiences[size_t(e)].created_frame);
    return it != by_frame.end() && it->second->has_truth() ? it->second : nullptr;
  };
  int loops = 0, loops_ok = 0, loops_bad = 0;
  std::vector<std::array<int, 2>> loop_links;
  for (const auto& [a, b] : run.links) {
    const int64_t fa = run.experiences[size_t(a)].created_frame,
                  fb = run.experiences[size_t(b)].created_frame;
    const bool loop = fa >= 0 && fb >= 0 && std::abs(fa - fb) > run.loop_link_min_frames;
    if (loop) {
      loop_links.push_back({a, b});
      continue;
    }
    c.Segment(ex[size_t(a)], ey[size_t(a)], ex[size_t(b)], ey[size_t(b)], color::kBlue, 1);
  }
  c.Dots(ex, ey, color::kBlue, DotRadius(ex.size()));
  for (const auto& [a, b] : loop_links) {
    ++loops;
    cv::Scalar col = color::kPurple;
    const Frame *ta = truth_of(a), *tb = truth_of(b);
    if (ta && tb && run.link_tolerance_m > 0) {
      const bool ok =
          std::hypot(ta->gt_x_m - tb->gt_x_m, ta->gt_y_m - tb->gt_y_m) <= run.link_tolerance_m;
      col = ok ? color::kGreen : color::kRed;
      (ok ? loops_ok : loops_bad) += 1;
    }
    c.Segment(ex[size_t(a)], ey[size_t(a)], ex[size_t(b)], ey[size_t(b)], col, 3);
    c.Marker(ex[size_t(a)], ey[size_t(a)], col, 8, true);
    c.Marker(ex[size_t(b)], ey[size_t(b)], col, 8, true);
  }
  for (const auto& f : run.frames) {
    if (f.has_truth()) {
      c.Marker(f.gt_x_m, f.gt_y_m, color::kBlack, 7);
      c.Label(f.gt_x_m, f.gt_y_m, "start", color::kBlack, /*force=*/true);
      break;
    }
  }
  std::vector<Chart::LegendEntry> legend;
  if (run.has_truth) legend.push_back({"ground truth", cv::Scalar(200, 200, 200)});
  legend.push_back({fmt::format("experiences ({}) and links ({})", run.experiences.size(),
                                run.links.size() - loop_links.size()),
                    color::kBlue});
  if (loops_ok)
    legend.push_back({fmt::format("loop closures, correct ({})", loops_ok), color::kGreen});
  if (loops_bad)
    legend.push_back({fmt::format("loop closures, wrong ({})", loops_bad), color::kRed});
  if (loops - loops_ok - loops_bad) {
    legend.push_back(
        {fmt::format("loop closures ({})", loops - loops_ok - loops_bad), color::kPurple});
  }
  if (!loops) legend.push_back({"no loop closures", color::kLightGrey});
  c.Legend(legend);
  return img;
}

}  // namespace ratsim::plots
