// Figure 3, recall_error.png.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>
#include <opencv2/imgproc.hpp>

#include "report/figures/figures.h"

namespace ratsim::plots {

namespace fs = std::filesystem;

// 3. Recall error per recalled frame against the tolerance, and its cumulative distribution.
cv::Mat RecallErrorFigure(const RunData& run) {
  const int w = 1200, h = 480, wl = 820;
  cv::Mat img = Canvas(w, h);
  std::vector<double> fx_in, e_in, fx_out, e_out, all, fx_history, e_history;
  for (const auto& f : run.frames) {
    if (!std::isfinite(f.recall_error_m)) continue;
    if (!f.scored) {
      fx_history.push_back(double(f.frame)), e_history.push_back(f.recall_error_m);
      continue;
    }
    all.push_back(f.recall_error_m);
    auto& x = f.recall_error_m <= run.tolerance_m ? fx_in : fx_out;
    auto& y = f.recall_error_m <= run.tolerance_m ? e_in : e_out;
    x.push_back(double(f.frame)), y.push_back(f.recall_error_m);
  }
  std::sort(all.begin(), all.end());
  double mean = 0;
  for (double v : all) mean += v;
  mean = all.empty() ? NAN : mean / double(all.size());
  // The y range shows the tolerance and most recalls; the rest are drawn on the top edge.
  const double p98 =
      all.empty() ? 0 : all[std::min(all.size() - 1, size_t(0.98 * double(all.size())))];
  const double top = std::max(1.6 * run.tolerance_m, 1.1 * p98);
  const double max = all.empty() ? 0 : all.back();
  const double ymax = max <= top ? std::max(1.1 * max, 1.3 * run.tolerance_m) : top;
  const std::string title =
      all.empty()
          ? "recall error: no recall with a known learning place"
          : fmt::format(
                "recall error: {} recalls, {} within {:g} m ({}), mean {:.2f} m, max {:.2f} m",
                all.size(), fx_in.size(), run.tolerance_m,
                Percent(double(fx_in.size()) / double(all.size())), mean, max);
  Chart a(img, {0, 0, wl, h}, {title, "frame", "distance to where the template was learnt (m)"});
  const double x0 = double(run.frames.front().frame),
               x1 = std::max(double(run.frames.back().frame), x0 + 1);
  a.SetRange(x0, x1, 0, ymax);
  a.DrawAxes();
  DrawLaps(a, run, true);
  a.HLine(run.tolerance_m, color::kBlack, fmt::format("tolerance {:g} m", run.tolerance_m), 1);
  std::vector<double> eh_clipped;
  for (double e : e_history) eh_clipped.push_back(std::min(e, ymax));
  a.Dots(fx_history, eh_clipped, color::kLightGrey, DotRadius(all.size()));
  a.Dots(fx_in, e_in, color::kGreen, DotRadius(all.size()));
  std::vector<double> clipped_x, clipped_y, far_x, far_y;
  for (size_t i = 0; i < e_out.size(); ++i) {
    (e_out[i] > ymax ? clipped_x : far_x).push_back(fx_out[i]);
    (e_out[i] > ymax ? clipped_y : far_y).push_back(e_out[i] > ymax ? ymax : e_out[i]);
  }
  a.Dots(far_x, far_y, color::kRed, DotRadius(all.size()));
  for (size_t i = 0; i < clipped_x.size(); ++i)
    a.Marker(clipped_x[i], ymax - 0.02 * ymax, color::kRed, 4);
  std::vector<Chart::LegendEntry> legend = {
      {fmt::format("within tolerance ({})", fx_in.size()), color::kGreen, true},
      {fmt::format("beyond tolerance ({})", fx_out.size()), color::kRed, true}};
  if (!fx_history.empty()) {
    legend.push_back({fmt::format("not scored: run first, history ({})", fx_history.size()),
                      color::kLightGrey, true});
  }
  if (!clipped_x.empty()) {
    legend.push_back({fmt::format("{} above {:.3g} m, drawn at the top", clipped_x.size(), ymax),
                      color::kRed, true});
  }
  a.Legend(legend);

  // Share of recalls with an error up to e.
  // Its own error range (up to the largest shown), so small errors keep their detail.
  Chart b(img, {wl, 0, w - wl, h}, {"recalls with error <= e", "e (m)", "share of recalls (%)"});
  b.SetRange(0, all.empty() ? ymax : std::min(ymax, std::max(1.05 * max, 1e-3)), 0, 100);
  b.DrawAxes();
  std::vector<double> cx, cy;
  for (size_t i = 0; i < all.size(); ++i) {
    cx.push_back(std::min(all[i], ymax));
    cy.push_back(100.0 * double(i + 1) / double(all.size()));
  }
  if (!all.empty()) cx.insert(cx.begin(), 0.0), cy.insert(cy.begin(), 0.0);
  b.Steps(cx, cy, color::kBlue, 2);
  b.VLine(run.tolerance_m, color::kBlack, 1);
  return img;
}

}  // namespace ratsim::plots
