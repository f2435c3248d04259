// Figure 6, fusion_super_templates.png.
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

// 6. Super template graph (the fusion paper, Fig. 10/11): the super template each frame learnt or
// recalled, over frames, coloured by what the recall means: a template learnt in the light near
// where the vehicle is (recognised), one learnt in the light elsewhere, one learnt in the dark.
cv::Mat FusionSuperTemplatesFigure(const RunData& run, const fs::path& csv) {
  std::map<std::string, size_t> col;
  auto on_header = [&](const std::vector<std::string>& h) {
    for (size_t i = 0; i < h.size(); ++i) col[h[i]] = i;
    for (const char* c : {"frame", "lap", "lights_on", "super_id", "super_learnt"}) {
      if (!col.count(c)) throw InputError(fmt::format("{}: line 1: no column '{}' in the header", csv.string(), c));
    }
  };
  struct Row {
    double frame, lap;
    bool dark, learnt;
    int id;
  };
  std::vector<Row> rows;
  auto on_row = [&](const std::vector<std::string>& v, int64_t line) {
    auto num = [&](const char* name) {
      const auto it = col.find(name);
      return Field{csv, line, it->first, v[it->second]}.Number();
    };
    rows.push_back({num("frame"), num("lap"), num("lights_on") == 0, num("super_learnt") != 0,
                    static_cast<int>(num("super_id"))});
  };
  ReadCsv(csv, on_header, on_row);
  if (rows.empty()) throw InputError(csv.string() + ": line 2: no frames");
  std::map<int64_t, const Frame*> truth;
  for (const auto& f : run.frames) {
    if (f.has_truth()) truth[f.frame] = &f;
  }
  double tolerance_m = run.tolerance_m;
  if (run.summary.is_object() && run.summary.contains("fusion")) {
    tolerance_m = JsonNumber(run.summary, {"fusion", "tolerance_m"}, tolerance_m);
  }
  // Where and in which light each super template was learnt.
  struct Learnt {
    double x = NAN, y = NAN;
    bool dark = false;
  };
  std::map<int, Learnt> learnt;
  enum Kind { kLearntLit, kLearntDark, kNear, kFar, kDarkTemplate, kKinds };
  std::vector<std::vector<double>> xs(kKinds), ys(kKinds);
  int64_t dark_frames = 0, dark_near = 0;
  for (const Row& r : rows) {
    const auto t = truth.find(static_cast<int64_t>(r.frame));
    const double x = t != truth.end() ? t->second->gt_x_m : NAN, y = t != truth.end() ? t->second->gt_y_m : NAN;
    Kind k;
    if (r.learnt) {
      learnt[r.id] = {x, y, r.dark};
      k = r.dark ? kLearntDark : kLearntLit;
    } else {
      const auto it = learnt.find(r.id);
      if (it == learnt.end()) continue;  // learnt before this run's frames (a loaded map)
      if (it->second.dark) {
        k = kDarkTemplate;
      } else {
        k = std::hypot(x - it->second.x, y - it->second.y) <= tolerance_m ? kNear : kFar;
      }
    }
    if (r.dark) {
      ++dark_frames;
      dark_near += k == kNear;
    }
    xs[k].push_back(r.frame);
    ys[k].push_back(r.id);
  }
  const int w = 1200, h = 560;
  cv::Mat img = Canvas(w, h);
  const json* fusion = run.params.is_object() && run.params.contains("fusion") ? &run.params["fusion"] : nullptr;
  const bool weighted = !(fusion && fusion->is_object() && fusion->contains("dynamic_weights") &&
                          (*fusion)["dynamic_weights"] == false);
  const std::string weighting = weighted ? "weighted" : "unweighted";
  Chart c(img, {0, 0, w, h},
          {fmt::format("super templates, {}: {} learnt; dark frames on a lit template within {:g} m: {} / {}",
                       weighting, learnt.size(), tolerance_m, dark_near, dark_frames),
           "frame", "super template id", false, true, 110});
  double id_max = 1;
  for (const auto& [id, l] : learnt) id_max = std::max(id_max, double(id));
  c.SetRange(rows.front().frame, std::max(rows.back().frame, rows.front().frame + 1), -0.02 * id_max, 1.04 * id_max);
  const cv::Rect pa = c.plot_area();
  for (size_t i = 0; i < rows.size(); ++i) {
    if (!rows[i].dark) continue;
    size_t j = i;
    while (j + 1 < rows.size() && rows[j + 1].dark) ++j;
    const int xa = std::max(pa.x, c.ToPx(rows[i].frame, 0).x);
    const int xb = std::min(pa.x + pa.width, c.ToPx(rows[j].frame, 0).x + 1);
    if (xb > xa) cv::rectangle(img, cv::Rect(xa, pa.y, xb - xa, pa.height), cv::Scalar(225, 225, 225), cv::FILLED);
    i = j;
  }
  c.DrawAxes();
  for (size_t i = 1; i < rows.size(); ++i) {
    if (rows[i].lap != rows[i - 1].lap && std::isfinite(rows[i].lap)) {
      c.VLine(rows[i].frame, color::kGrey, 1);
      c.Label(rows[i].frame, c.y1(), fmt::format("lap {}", int(rows[i].lap)), color::kGrey, /*force=*/true);
    }
  }
  const cv::Scalar colours[kKinds] = {color::kBlack, color::kPurple, color::kTp, color::kFp, color::kBlue};
  const char* names[kKinds] = {"learnt with the lights on", "learnt in the dark",
                               "recalls a lit template learnt near here", "recalls a lit template learnt elsewhere",
                               "recalls a template learnt in the dark"};
  std::vector<Chart::LegendEntry> entries;
  for (int k = 0; k < kKinds; ++k) {
    c.Dots(xs[k], ys[k], colours[k], k <= kLearntDark ? 2 : 1);
    entries.push_back({fmt::format("{} ({})", names[k], xs[k].size()), colours[k], true});
  }
  if (dark_frames > 0) entries.push_back({"lights off (shaded)", cv::Scalar(200, 200, 200)});
  c.Legend(entries);
  return img;
}

}  // namespace ratsim::plots
