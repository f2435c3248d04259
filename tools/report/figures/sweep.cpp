// Figure 8, the sweep figures (sweep_*.png).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>
#include <vector>
#include <opencv2/imgproc.hpp>

#include "report/figures/figures.h"

namespace ratsim::plots {

namespace fs = std::filesystem;

// One curve per group through its trials in order of increasing td, arrows pointing that way.
cv::Mat SweepFigure(const std::vector<Trial>& trials, const std::string& title,
                    const std::string& y_label, double y_scale, double Trial::*y_field) {
  cv::Mat img = Canvas(900, 650);
  std::vector<std::string> groups;
  for (const auto& t : trials) {
    if (std::find(groups.begin(), groups.end(), t.group) == groups.end()) groups.push_back(t.group);
  }
  std::vector<double> xs, ys;
  for (const auto& t : trials) {
    if (std::isfinite(t.recall) && std::isfinite(t.*y_field))
      xs.push_back(100 * t.recall), ys.push_back(y_scale * t.*y_field);
  }
  Chart c(img, {0, 0, 900, 650}, {title, "recall (%)", y_label});
  c.FitRange({&xs}, {&ys}, 0.08);
  if (y_scale == 100)
    c.SetRange(c.x0(), c.x1(), c.y0(), std::min(c.y1(), 100.0 + 0.08 * (c.y1() - c.y0())));
  else
    c.SetRange(c.x0(), c.x1(), std::max(0.0, c.y0()), c.y1());
  c.DrawAxes();
  std::vector<Chart::LegendEntry> legend;
  std::vector<std::tuple<double, double, std::string, cv::Scalar>> labels;
  for (size_t g = 0; g < groups.size(); ++g) {
    std::vector<const Trial*> ts;
    for (const auto& t : trials) {
      if (t.group == groups[g] && std::isfinite(t.recall) && std::isfinite(t.*y_field))
        ts.push_back(&t);
    }
    std::stable_sort(ts.begin(), ts.end(),
                     [](const Trial* a, const Trial* b) { return a->td < b->td; });
    const cv::Scalar col = PaletteColor(g);
    std::vector<double> x, y;
    for (const auto* t : ts) x.push_back(100 * t->recall), y.push_back(y_scale * t->*y_field);
    c.Line(x, y, col, 2);
    cv::Mat roi = img(c.plot_area());
    for (size_t i = 1; i < x.size(); ++i) {
      // An arrow head halfway along each segment: the direction of increasing td.
      const cv::Point a = c.ToPx(x[i - 1], y[i - 1]) - c.plot_area().tl(),
                      b = c.ToPx(x[i], y[i]) - c.plot_area().tl();
      const double len = std::hypot(b.x - a.x, b.y - a.y);
      if (len < 14) continue;
      const cv::Point2d m = 0.5 * (cv::Point2d(a) + cv::Point2d(b)),
                        u = (cv::Point2d(b) - cv::Point2d(a)) / len;
      cv::arrowedLine(roi, cv::Point(m - 5 * u), cv::Point(m + 5 * u), col, 2, cv::LINE_AA, 0, 1.2);
    }
    c.Dots(x, y, col, 4);
    for (const auto* t : ts) {
      const std::string text = std::isfinite(t->td) ? fmt::format("{:g}", t->td) : t->label;
      labels.emplace_back(100 * t->recall, y_scale * t->*y_field, text, col);
    }
    legend.push_back(
        {fmt::format("{} ({} trials)", groups[g].empty() ? "(no group)" : groups[g], ts.size()),
         col});
  }
  c.Legend(legend);
  // Labels last, each only where it overlaps no earlier one: sparse, never a smear.
  for (const auto& [x, y, text, col] : labels) c.Label(x, y, text, col);
  Text(img, "labels: TD; arrows: towards increasing TD", {8, img.rows - 10}, kTickScale,
       color::kGrey);
  return img;
}

}  // namespace ratsim::plots
