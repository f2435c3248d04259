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

// profile.csv (run --profile): resident memory, per-frame CPU and wall time and the map's size
// over frames. The CPU columns are optional (a profile.csv written before they existed).
cv::Mat ProfileFigure(const fs::path& csv) {
  std::map<std::string, size_t> col;
  std::vector<double> fx, wall, rss, templates, experiences;
  // CPU time per frame, ms: the source (simulation), SLAM, its template match, SLAM without it.
  std::vector<double> sim, slam, match, slam_rest, heap;
  bool has_cpu = false;
  auto on_header = [&](const std::vector<std::string>& h) {
    for (size_t i = 0; i < h.size(); ++i) col[h[i]] = i;
    for (const char* c : {"frame", "wall_ms", "rss_mb", "templates", "experiences"}) {
      if (!col.count(c)) throw InputError(fmt::format("{}: line 1: no column '{}' in the header", csv.string(), c));
    }
    has_cpu = col.count("sim_cpu_ms") && col.count("slam_cpu_ms") && col.count("match_cpu_ms") &&
              col.count("heap_mb");
  };
  auto on_row = [&](const std::vector<std::string>& v, int64_t line) {
    auto num = [&](const char* name) { return Field{csv, line, name, v[col.at(name)]}.Number(); };
    fx.push_back(num("frame"));
    wall.push_back(num("wall_ms"));
    rss.push_back(num("rss_mb"));
    templates.push_back(num("templates"));
    experiences.push_back(num("experiences"));
    if (has_cpu) {
      sim.push_back(num("sim_cpu_ms"));
      slam.push_back(num("slam_cpu_ms"));
      match.push_back(num("match_cpu_ms"));
      slam_rest.push_back(slam.back() - match.back());
      heap.push_back(num("heap_mb"));
    }
  };
  ReadCsv(csv, on_header, on_row);
  if (fx.empty()) throw InputError(csv.string() + ": line 2: no frames");
  // Per-frame time is noisy: the median (and 95th percentile) of windows of 1 % of the run.
  const size_t window = std::max<size_t>(1, fx.size() / 100);
  std::vector<double> wx;
  for (size_t i = 0; i < fx.size(); i += window) wx.push_back(fx[i + (std::min(fx.size(), i + window) - i - 1) / 2]);
  auto windowed = [&](const std::vector<double>& y, int percent) {
    std::vector<double> out;
    for (size_t i = 0; i < y.size(); i += window) {
      std::vector<double> w(y.begin() + static_cast<std::ptrdiff_t>(i),
                            y.begin() + static_cast<std::ptrdiff_t>(std::min(y.size(), i + window)));
      std::sort(w.begin(), w.end());
      out.push_back(w[std::min(w.size() - 1, (w.size() - 1) * static_cast<size_t>(percent) / 100)]);
    }
    return out;
  };
  const std::vector<double> median = windowed(wall, 50), p95 = windowed(wall, 95);
  const int panels = has_cpu ? 5 : 3;
  const int width = 1200, h = 300;
  cv::Mat img = Canvas(width, panels * h);
  constexpr int kLeft = 100;
  const double x0 = fx.front(), x1 = std::max(fx.back(), fx.front() + 1);
  auto panel = [&](int row, const std::string& title, const std::string& y_label,
                   const std::vector<std::pair<const std::vector<double>*, const std::vector<double>*>>& curves,
                   const std::vector<Chart::LegendEntry>& legend, bool from_zero) {
    Chart c(img, cv::Rect(0, row * h, width, h),
            {title, row == panels - 1 ? "frame" : "", y_label, false, true, kLeft});
    std::vector<const std::vector<double>*> xs, ys;
    for (const auto& [x, y] : curves) xs.push_back(x), ys.push_back(y);
    c.FitRange(xs, ys);
    c.SetRange(x0, x1, from_zero ? std::min(0.0, c.y0()) : c.y0(), c.y1());
    c.DrawAxes();
    for (size_t i = 0; i < curves.size(); ++i) c.Line(*curves[i].first, *curves[i].second, legend[i].color, 2);
    c.Legend(legend);
  };
  // Memory from its own minimum, so growth is visible; the others from zero.
  int row = 0;
  panel(row++, "Resident memory", "MB", {{&fx, &rss}}, {{"resident set size", color::kBlue}}, false);
  if (has_cpu) {
    panel(row++, "Heap in use", "MB", {{&fx, &heap}}, {{"malloc'd bytes in use", color::kBrown}}, false);
    const std::vector<double> sim_m = windowed(sim, 50), slam_m = windowed(slam, 50), match_m = windowed(match, 50),
                              rest_m = windowed(slam_rest, 50);
    panel(row++, "CPU time per frame (median of windows of 1 % of the frames)", "ms",
          {{&wx, &sim_m}, {&wx, &slam_m}, {&wx, &match_m}, {&wx, &rest_m}},
          {{"simulation (all threads)", color::kBlue},
           {"SLAM", color::kOrange},
           {"template match", color::kGreen},
           {"SLAM without the match", color::kPurple}},
          true);
  }
  panel(row++, "Wall time per frame (simulation, slam, recording)", "ms", {{&wx, &median}, {&wx, &p95}},
        {{"median", color::kBlue}, {"95th percentile", color::kOrange}}, true);
  panel(row++, "Map size", "count", {{&fx, &templates}, {&fx, &experiences}},
        {{"templates", color::kGreen}, {"experiences", color::kPurple}}, true);
  return img;
}

}  // namespace ratsim::plots
