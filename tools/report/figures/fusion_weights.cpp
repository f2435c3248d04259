// Figure 5, fusion_weights.png.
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
using nlohmann::json;

// 5. Fusion (the fusion paper, Fig. 9): each sensor's weight and recognition rate per frame from
// fusion.csv, dark frames shaded, laps marked.
cv::Mat FusionWeightsFigure(const RunData& run, const fs::path& csv) {
  std::map<std::string, size_t> col;
  std::vector<std::string> sensors;
  std::vector<double> fx, lap, dark, chi;
  std::vector<std::vector<double>> weight, rate;
  auto on_header = [&](const std::vector<std::string>& h) {
    for (size_t i = 0; i < h.size(); ++i) col[h[i]] = i;
    for (const char* c : {"frame", "lap", "lights_on", "chi"}) {
      if (!col.count(c)) throw InputError(fmt::format("{}: line 1: no column '{}' in the header", csv.string(), c));
    }
    const std::string tail = "_weight";
    for (const auto& name : h) {
      if (name.size() > tail.size() && name.compare(name.size() - tail.size(), tail.size(), tail) == 0) {
        const std::string sensor = name.substr(0, name.size() - tail.size());
        if (!col.count(sensor + "_r")) {
          throw InputError(fmt::format("{}: line 1: no column '{}_r' in the header", csv.string(), sensor));
        }
        sensors.push_back(sensor);
      }
    }
    if (sensors.empty()) throw InputError(csv.string() + ": line 1: no <sensor>_weight column");
    weight.resize(sensors.size());
    rate.resize(sensors.size());
  };
  auto on_row = [&](const std::vector<std::string>& v, int64_t line) {
    auto num = [&](const std::string& name) {
      const auto it = col.find(name);
      return Field{csv, line, it->first, v[it->second]}.Number();
    };
    fx.push_back(num("frame"));
    lap.push_back(num("lap"));
    dark.push_back(num("lights_on") == 0 ? 1 : 0);
    chi.push_back(num("chi"));
    for (size_t i = 0; i < sensors.size(); ++i) {
      weight[i].push_back(num(sensors[i] + "_weight"));
      rate[i].push_back(num(sensors[i] + "_r"));
    }
  };
  ReadCsv(csv, on_header, on_row);
  if (fx.empty()) throw InputError(csv.string() + ": line 2: no frames");
  const int w = 1200, h1 = 420, h2 = 300;
  cv::Mat img = Canvas(w, h1 + h2);
  const double x0 = fx.front(), x1 = std::max(fx.back(), fx.front() + 1);
  size_t n_dark = 0;
  for (double d : dark) n_dark += d > 0;
  constexpr int kLeft = 110;
  auto panel = [&](cv::Rect area, const std::string& title, const std::string& y_label,
                   const std::vector<std::vector<double>>& ys, const std::vector<std::string>& labels,
                   bool legend, bool with_chi) {
    Chart c(img, area, {title, area.y > 0 ? "frame" : "", y_label, false, true, kLeft});
    c.SetRange(x0, x1, -0.03, 1.05);
    // Dark frames as a light band behind everything (drawn before the axes' grid).
    const cv::Rect pa = c.plot_area();
    for (size_t i = 0; i < fx.size(); ++i) {
      if (dark[i] == 0) continue;
      size_t j = i;
      while (j + 1 < fx.size() && dark[j + 1] > 0) ++j;
      const int xa = std::max(pa.x, c.ToPx(fx[i], 0).x), xb = std::min(pa.x + pa.width, c.ToPx(fx[j], 0).x + 1);
      if (xb > xa) cv::rectangle(img, cv::Rect(xa, pa.y, xb - xa, pa.height), cv::Scalar(225, 225, 225), cv::FILLED);
      i = j;
    }
    c.DrawAxes();
    for (size_t i = 1; i < fx.size(); ++i) {
      if (lap[i] != lap[i - 1] && std::isfinite(lap[i])) {
        c.VLine(fx[i], color::kGrey, 1);
        c.Label(fx[i], c.y1(), fmt::format("lap {}", int(lap[i])), color::kGrey, /*force=*/true);
      }
    }
    std::vector<Chart::LegendEntry> entries;
    for (size_t i = 0; i < ys.size(); ++i) {
      c.Line(fx, ys[i], PaletteColor(i), 2);
      entries.push_back({labels[i], PaletteColor(i)});
    }
    if (with_chi) {
      c.Steps(fx, chi, color::kBlack, 1);
      entries.push_back({"chi (majority familiar)", color::kBlack});
    }
    if (legend || with_chi) {
      if (n_dark > 0) entries.push_back({"lights off (shaded)", cv::Scalar(200, 200, 200)});
      c.Legend(entries);
    }
  };
  // Legend names of the weight panel carry each sensor's mean weight in the dark (summary.json).
  std::vector<std::string> names = sensors;
  if (run.summary.is_object() && run.summary.contains("fusion")) {
    const json& mw = run.summary["fusion"]["dark"]["mean_weight"];
    for (size_t i = 0; i < sensors.size(); ++i) {
      if (mw.is_object() && mw.contains(sensors[i]) && mw[sensors[i]].is_number()) {
        names[i] += fmt::format(" (dark mean {:.2f})", mw[sensors[i]].get<double>());
      }
    }
  }
  const std::string title = fmt::format("sensor weights w per frame ({} frames, {} in the dark)", fx.size(), n_dark);
  panel({0, 0, w, h1}, title, "weight w", weight, names, true, false);
  panel({0, h1, w, h2}, "recognition rate r per frame (chi = 1 when most sensors have r > 0.5)", "r", rate, sensors,
        false, true);
  return img;
}

}  // namespace ratsim::plots
