// Figure 2, templates.png.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>
#include <opencv2/imgproc.hpp>

#include "report/figures/figures.h"

namespace ratsim::plots {

namespace fs = std::filesystem;

// 2. Template id, score and threshold over the frames; a strip of conditions below.
cv::Mat TemplatesFigure(const RunData& run) {
  bool any_corrupted = false, any_dark = false, any_fault = false;
  for (const auto& f : run.frames) {
    any_corrupted |= f.corrupted;
    any_dark |= f.lights_on == 0;
    any_fault |= !f.camera_fault.empty() && f.camera_fault != "none";
  }
  const bool strip =
      run.has_phases || run.has_lap || run.has_lights || run.has_fault || any_corrupted;
  // Strip rows: lap, lights off, camera fault (also shown empty when lights are known), corrupted.
  const int strip_rows = run.has_phases + run.has_lap + run.has_lights +
                         (run.has_fault || any_fault || run.has_lights) + 1;
  const int w = 1200, h1 = 440, h2 = 260, h3 = strip ? 62 + 22 * strip_rows : 0;
  cv::Mat img = Canvas(w, h1 + h2 + h3);
  std::vector<double> fx;
  for (const auto& f : run.frames) fx.push_back(double(f.frame));
  const double x0 = fx.front(), x1 = std::max(fx.back(), fx.front() + 1);

  // Template id per frame, one colour per class.
  std::vector<double> ids;
  for (const auto& f : run.frames) ids.push_back(f.template_id >= 0 ? f.template_id : NAN);
  std::string title = "template per frame";
  if (!run.has_truth)
    title += " (learnt / recalled)";
  else
    title += fmt::format(" ({})", ClassSourceNote(run));
  constexpr int kLeft = 110;  // the same for every panel, so their frame axes line up
  Chart a(img, {0, 0, w, h1}, {title, "", "template id", false, true, kLeft});
  double id_max = 0;
  for (double v : ids)
    if (std::isfinite(v)) id_max = std::max(id_max, v);
  a.SetRange(x0, x1, -0.02 * (id_max + 1), 1.02 * (id_max + 1));
  a.DrawAxes();
  DrawLaps(a, run, true);
  std::vector<Chart::LegendEntry> legend;
  for (Class k : ClassesInUse(run)) {
    std::vector<double> x, y;
    for (size_t i = 0; i < run.frames.size(); ++i) {
      if (run.frames[i].cls == k) x.push_back(fx[i]), y.push_back(ids[i]);
    }
    a.Dots(x, y, ClassColor(k), DotRadius(run.frames.size()));
    legend.push_back(
        {fmt::format("{} ({})", ClassLegend(k, run.tolerance_m), x.size()), ClassColor(k), true});
  }
  for (const bool scored : {true, false}) {
    std::vector<double> x, y;
    for (size_t i = 0; i < run.frames.size(); ++i) {
      const auto& f = run.frames[i];
      if (f.cls == Class::kSkipped && f.scored == scored && std::isfinite(ids[i]))
        x.push_back(fx[i]), y.push_back(ids[i]);
    }
    if (x.empty()) continue;
    const cv::Scalar col = scored ? color::kGrey : color::kLightGrey;
    a.Dots(x, y, col, DotRadius(run.frames.size()));
    legend.push_back(
        {fmt::format("{} ({})", scored ? "skipped" : "not scored: run first, history", x.size()),
         col, true});
  }
  a.Legend(legend);

  // Score D of the best template against its threshold T: learnt when D >= T.
  std::vector<double> score, thr;
  for (const auto& f : run.frames) score.push_back(f.score), thr.push_back(f.threshold);
  Chart b(img, {0, h1, w, h2},
          {"difference to the best template (D) and its threshold (T): learnt when D >= T",
           strip ? "" : "frame", "D, T", false, true, kLeft});
  b.FitRange({&fx}, {&score, &thr}, 0.05);
  b.SetRange(x0, x1, std::min(0.0, b.y0()), b.y1());
  b.DrawAxes();
  DrawLaps(b, run, false);
  b.Line(fx, score, color::kBlue, 1);
  b.Line(fx, thr, color::kOrange, 2);
  b.Legend({{"D (score)", color::kBlue}, {"T (threshold)", color::kOrange}});

  if (strip) {
    // Rows of the strip: lap, lights off, camera fault, corrupted.
    struct Row {
      std::string name;
      std::vector<std::pair<size_t, cv::Scalar>> marks;
    };
    std::vector<Row> rows;
    std::vector<std::pair<size_t, std::string>> phase_starts;
    if (run.has_phases) {
      Row r{"phase", {}};
      for (size_t i = 0; i < run.frames.size(); ++i) {
        if (i == 0 || run.frames[i].phase != run.frames[i - 1].phase)
          phase_starts.emplace_back(i, run.frames[i].phase);
        r.marks.emplace_back(
            i, phase_starts.size() % 2 ? cv::Scalar(225, 215, 200) : cv::Scalar(200, 185, 160));
      }
      rows.push_back(r);
    }
    if (run.has_lap) {
      Row r{"lap", {}};
      for (size_t i = 0; i < run.frames.size(); ++i) {
        r.marks.emplace_back(
            i, run.frames[i].lap % 2 ? cv::Scalar(200, 200, 200) : cv::Scalar(235, 235, 235));
      }
      rows.push_back(r);
    }
    if (run.has_lights) {
      Row r{"lights off", {}};
      for (size_t i = 0; i < run.frames.size(); ++i) {
        if (run.frames[i].lights_on == 0) r.marks.emplace_back(i, cv::Scalar(60, 40, 40));
      }
      rows.push_back(r);
    }
    std::vector<std::string> fault_kinds;
    if (run.has_fault || any_fault) {
      Row r{"camera fault", {}};
      for (size_t i = 0; i < run.frames.size(); ++i) {
        const std::string& k = run.frames[i].camera_fault;
        if (k.empty() || k == "none") continue;
        auto it = std::find(fault_kinds.begin(), fault_kinds.end(), k);
        if (it == fault_kinds.end()) it = fault_kinds.insert(fault_kinds.end(), k);
        r.marks.emplace_back(i, FaultColor(size_t(it - fault_kinds.begin())));
      }
      rows.push_back(r);
    } else if (run.has_lights) {
      rows.push_back({"camera fault", {}});
    }
    {
      Row r{"corrupted", {}};
      for (size_t i = 0; i < run.frames.size(); ++i) {
        if (run.frames[i].corrupted) r.marks.emplace_back(i, color::kBlack);
      }
      rows.push_back(r);
    }
    Chart s(img, {0, h1 + h2, w, h3}, {"", "frame", "", false, false, kLeft, false});
    s.SetRange(x0, x1, 0, double(rows.size()));
    s.DrawAxes();
    const cv::Rect pa = s.plot_area();
    for (size_t r = 0; r < rows.size(); ++r) {
      const int top = pa.y + int(std::lround(pa.height * r / double(rows.size())));
      const int bottom = pa.y + int(std::lround(pa.height * (r + 1) / double(rows.size())));
      for (const auto& [i, col] : rows[r].marks) {
        const double xa = fx[i], xb = i + 1 < fx.size() ? fx[i + 1] : fx[i] + 1;
        const int pxa = s.ToPx(xa, 0).x, pxb = std::max(pxa + 1, s.ToPx(xb, 0).x);
        cv::rectangle(img, cv::Rect(cv::Point(pxa, top + 2), cv::Point(pxb, bottom - 2)) & pa, col,
                      cv::FILLED);
      }
      if (r > 0) cv::line(img, {pa.x, top}, {pa.x + pa.width, top}, color::kLightGrey, 1);
      Text(img, rows[r].name, {pa.x - 8, (top + bottom) / 2 + 5}, kTickScale, color::kBlack,
           Align::kRight);
      if (rows[r].marks.empty()) {
        Text(img, "none", {pa.x + 6, (top + bottom) / 2 + 5}, kTickScale, color::kGrey);
      }
      if (rows[r].name == "phase") {
        for (const auto& [i, name] : phase_starts) {
          Text(img, name, {s.ToPx(fx[i], 0).x + 4, (top + bottom) / 2 + 5}, kTickScale,
               color::kBlack);
        }
      }
    }
    DrawLaps(s, run, false);
    if (!fault_kinds.empty()) {
      std::vector<Chart::LegendEntry> fl;
      for (size_t k = 0; k < fault_kinds.size(); ++k)
        fl.push_back({fault_kinds[k], FaultColor(k), true});
      int x = pa.x + pa.width;
      for (auto it = fl.rbegin(); it != fl.rend(); ++it) {
        x -= TextSize(it->name, kTickScale).width + 22;
        cv::circle(img, {x, pa.y + pa.height + 30}, 4, it->color, cv::FILLED, cv::LINE_AA);
        Text(img, it->name, {x + 8, pa.y + pa.height + 35}, kTickScale, color::kBlack);
      }
    }
  }
  return img;
}

}  // namespace ratsim::plots
