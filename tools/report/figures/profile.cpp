// Figure 7, profile.png.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>
#include <opencv2/imgproc.hpp>

#include "common/errors.h"
#include "report/csv_table.h"
#include "report/figures/figures.h"

namespace ratsim::plots {

namespace fs = std::filesystem;

// profile.csv (run --profile): resident memory, per-frame time and the map's size over frames.
cv::Mat ProfileFigure(const fs::path& csv) {
  std::map<std::string, size_t> col;
  std::vector<double> fx, wall, rss, templates, experiences;
  auto on_header = [&](const std::vector<std::string>& h) {
    for (size_t i = 0; i < h.size(); ++i) col[h[i]] = i;
    for (const char* c : {"frame", "wall_ms", "rss_mb", "templates", "experiences"}) {
      if (!col.count(c)) throw InputError(fmt::format("{}: line 1: no column '{}' in the header", csv.string(), c));
    }
  };
  auto on_row = [&](const std::vector<std::string>& v, int64_t line) {
    auto num = [&](const char* name) { return Field{csv, line, name, v[col.at(name)]}.Number(); };
    fx.push_back(num("frame"));
    wall.push_back(num("wall_ms"));
    rss.push_back(num("rss_mb"));
    templates.push_back(num("templates"));
    experiences.push_back(num("experiences"));
  };
  ReadCsv(csv, on_header, on_row);
  if (fx.empty()) throw InputError(csv.string() + ": line 2: no frames");
  // Per-frame time is noisy: the median and 95th percentile of windows of 1 % of the run.
  const size_t window = std::max<size_t>(1, fx.size() / 100);
  std::vector<double> wx, median, p95;
  for (size_t i = 0; i < fx.size(); i += window) {
    std::vector<double> w(wall.begin() + static_cast<std::ptrdiff_t>(i),
                          wall.begin() + static_cast<std::ptrdiff_t>(std::min(fx.size(), i + window)));
    std::sort(w.begin(), w.end());
    wx.push_back(fx[i + (w.size() - 1) / 2]);
    median.push_back(w[(w.size() - 1) / 2]);
    p95.push_back(w[std::min(w.size() - 1, w.size() * 95 / 100)]);
  }
  const int width = 1200, h = 300;
  cv::Mat img = Canvas(width, 3 * h);
  constexpr int kLeft = 100;
  const double x0 = fx.front(), x1 = std::max(fx.back(), fx.front() + 1);
  auto panel = [&](int row, const std::string& title, const std::string& y_label,
                   const std::vector<std::pair<const std::vector<double>*, const std::vector<double>*>>& curves,
                   const std::vector<Chart::LegendEntry>& legend, bool from_zero) {
    Chart c(img, cv::Rect(0, row * h, width, h), {title, row == 2 ? "frame" : "", y_label, false, true, kLeft});
    std::vector<const std::vector<double>*> xs, ys;
    for (const auto& [x, y] : curves) xs.push_back(x), ys.push_back(y);
    c.FitRange(xs, ys);
    c.SetRange(x0, x1, from_zero ? std::min(0.0, c.y0()) : c.y0(), c.y1());
    c.DrawAxes();
    for (size_t i = 0; i < curves.size(); ++i) c.Line(*curves[i].first, *curves[i].second, legend[i].color, 2);
    c.Legend(legend);
  };
  // Memory from its own minimum, so growth is visible; the others from zero.
  panel(0, "Resident memory", "MB", {{&fx, &rss}}, {{"resident set size", color::kBlue}}, false);
  panel(1, "Wall time per frame (simulation, slam, recording)", "ms", {{&wx, &median}, {&wx, &p95}},
        {{"median", color::kBlue}, {"95th percentile", color::kOrange}}, true);
  panel(2, "Map size", "count", {{&fx, &templates}, {&fx, &experiences}},
        {{"templates", color::kGreen}, {"experiences", color::kPurple}}, true);
  return img;
}

}  // namespace ratsim::plots
