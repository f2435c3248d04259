// Figure 4, template_graph.png.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>
#include <opencv2/imgproc.hpp>

#include "report/figures/figures.h"

namespace ratsim::plots {

namespace fs = std::filesystem;

// 4. The frames' classes on the ground-truth path, one panel per class (revisits overlap, so one
// map would hide the first pass under the second); FP frames joined to where their template was
// learnt (Milford & Wyeth 2010, Fig. 8).
cv::Mat ClassMapFigure(const RunData& run) {
  const int side = 600, title_h = 40;
  cv::Mat img = Canvas(2 * side, 2 * side + title_h);
  CanvasTitle(img, fmt::format("frame classes on the ground truth ({})", ClassSourceNote(run)), 26);
  std::vector<double> tx, ty;
  TruthPath(run, tx, ty);
  const auto learnt_at = LearntAt(run);
  std::vector<Class> panels = ClassesInUse(run);
  for (size_t p = 0; p < 4; ++p) {
    const cv::Rect area(int(p % 2) * side, title_h + int(p / 2) * side, side, side);
    const bool all_panel = p >= panels.size();
    std::vector<double> x, y;
    for (const auto& f : run.frames) {
      if (!f.has_truth()) continue;
      if (all_panel ? f.cls != Class::kSkipped : f.cls == panels[p])
        x.push_back(f.gt_x_m), y.push_back(f.gt_y_m);
    }
    const std::string name = all_panel ? "all classes" : ClassLegend(panels[p], run.tolerance_m);
    // Every panel has the same labels, so all four get the same plot size and range.
    Chart c(img, area,
            {fmt::format("{}: {}", name, Frames(all_panel ? x.size() : Count(run, panels[p]))),
             "x (m)", "y (m)", true});
    c.FitRange({&tx}, {&ty}, 0.04);
    c.DrawAxes();
    c.Line(tx, ty, color::kLightGrey, 2);
    if (all_panel) {
      for (const auto& f : run.frames) {
        if (f.has_truth() && f.cls != Class::kSkipped)
          c.Dots({f.gt_x_m}, {f.gt_y_m}, ClassColor(f.cls), 2);
      }
      continue;
    }
    const Class k = panels[p];
    if (k == Class::kFp || k == Class::kRecalledFar) {
      for (const auto& f : run.frames) {
        auto it = learnt_at.find(f.template_id);
        if (f.cls != k || !f.has_truth() || it == learnt_at.end()) continue;
        c.Segment(f.gt_x_m, f.gt_y_m, it->second[0], it->second[1], cv::Scalar(150, 150, 240), 1);
        c.Marker(it->second[0], it->second[1], color::kBlack, 5, /*cross=*/true);
      }
    }
    c.Dots(x, y, ClassColor(k), 3);
    if ((k == Class::kFp || k == Class::kRecalledFar) && !x.empty()) {
      c.Legend({{"frame", ClassColor(k), true},
                {"to where (x) its template was learnt", cv::Scalar(150, 150, 240)}});
    }
  }
  return img;
}

}  // namespace ratsim::plots
