#include "cli/place_recorder.h"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "cli/run_recorder.h"
#include "common/tum_line.h"
#include "ratsim/geometry/angles.h"
#include "ratsim/text/number_text.h"

namespace ratsim {
namespace {

using nlohmann::json;

std::string Fixed(double v, const char* spec) {
  return std::isnan(v) ? std::string("-") : fmt::format(fmt::runtime(spec), v);
}

}  // namespace

PlaceRecorder::PlaceRecorder(const RunFolder& folder, const scenarios::EvaluationConfig& evaluation,
                             std::vector<std::string> extra_columns)
    : folder_(folder), evaluation_(evaluation), extra_columns_(extra_columns.size()) {
  frames_.open(folder / "frames.csv", std::ios::binary);
  trajectory_.open(folder / "trajectory.txt", std::ios::binary);
  truth_.open(folder / "groundtruth.txt", std::ios::binary);
  // RatSLAM's column names where the meaning is the same, so plots and the report read both.
  frames_ << "frame,timestamp_s,image,corrupted,template_id,template_learnt,map_x_m,map_y_m,map_th_rad,gt_x_m,"
             "gt_y_m,gt_yaw_rad";
  for (const auto& c : extra_columns) frames_ << "," << c;
  frames_ << "\n";
  trajectory_ << "# timestamp tx ty tz qx qy qz qw (the system's estimate)\n";
  truth_ << "# timestamp tx ty tz qx qy qz qw (ground truth, planar)\n";
}

void PlaceRecorder::Add(const scenarios::FrameRecord& r, const scenarios::PlaceDecision& d,
                        const std::string& image, const std::vector<std::string>& extra) {
  if (extra.size() != extra_columns_) throw std::logic_error("PlaceRecorder: extra column count");
  ++frames_added_;
  undecided_ += d.undecided;
  if (!d.undecided) (d.new_place ? new_places_ : recalls_) += 1;
  const auto& p = d.pose;
  const auto& t = r.truth;
  frames_ << fmt::format("{},{},{},{:d},{},{:d},{},{},{},{},{},{}", r.frame,
                         ExactNumber(r.timestamp_s), image, d.undecided, d.place_id, d.new_place,
                         p ? ExactNumber(p->x_m) : "", p ? ExactNumber(p->y_m) : "",
                         p ? ExactNumber(p->yaw_rad) : "", t ? ExactNumber(t->x_m) : "",
                         t ? ExactNumber(t->y_m) : "", t ? ExactNumber(t->yaw_rad) : "");
  for (const auto& v : extra) frames_ << "," << v;
  frames_ << "\n";
  if (p) trajectory_ << TumLine(r.timestamp_s, p->x_m, p->y_m, p->yaw_rad);
  if (t) truth_ << TumLine(r.timestamp_s, t->x_m, t->y_m, t->yaw_rad);
}

json PlaceRecorder::Finish(const scenarios::RunResult& run, json s, double elapsed_s) {
  const scenarios::Metrics& m = run.metrics;
  const std::vector<scenarios::FrameRecord>& records = run.records;
  if (static_cast<std::int64_t>(records.size()) != frames_added_) {
    throw std::logic_error("PlaceRecorder: the run's records are not the frames added");
  }
  frames_.close();
  trajectory_.close();
  truth_.close();
  if (!frames_ || !trajectory_ || !truth_) {
    throw std::runtime_error("cannot write frames.csv / trajectory.txt / groundtruth.txt");
  }
  const auto n = static_cast<std::int64_t>(records.size());
  s["frames"] = n;
  s["new_places"] = new_places_;
  s["frames_recalled"] = recalls_;
  s["frames_undecided"] = undecided_;
  const scenarios::Coverage& c = m.coverage;
  s["coverage"] = {{"frames", c.frames}, {"dropped", c.dropped}, {"undecided", c.undecided},
                   {"decided", c.decided}, {"decided_share", c.frames > 0 ? json(c.decided_share()) : json(nullptr)}};
  std::string text = fmt::format("frames {}  new places {}  frames recalled {}  undecided {}\n", n, new_places_,
                                 recalls_, undecided_);
  if (m.evaluation) {
    WriteTextFile(folder_ / "metrics.json", m.ToJson(/*with_extra=*/false).dump(2) + "\n");
    std::string classes = "frame,pr_class,er_class,scored\n";
    for (size_t i = 0; i < records.size(); ++i) {
      classes += fmt::format("{},{},{},{:d}\n", records[i].frame,
                             scenarios::ToString(m.evaluation->precision_recall.frames[i]),
                             scenarios::ToString(m.evaluation->error_recall.frames[i]), records[i].scored);
    }
    WriteTextFile(folder_ / "frame_classes.csv", classes);
    const auto& pr = m.evaluation->precision_recall.counts;
    text += fmt::format("precision {}  recall {} ({:g} m / {:g} deg); loop-closure recall {}; frames decided {} "
                        "of {} (metrics.json)\n",
                        Fixed(pr.precision(), "{:.3f}"), Fixed(pr.recall(), "{:.3f}"), evaluation_.pr_distance_m,
                        evaluation_.pr_heading_rad * 180 / geometry::kPi, Fixed(m.evaluation->loop_closure.recall, "{:.3f}"),
                        c.decided, c.frames);
    if (m.evaluation->coverage) text += CoverageText(*m.evaluation->coverage);
  }
  const double fps = elapsed_s > 0 ? static_cast<double>(n) / elapsed_s : 0.0;
  WriteTextFile(folder_ / "summary.json", s.dump(2) + "\n");
  WriteTextFile(folder_ / "timing.json", json({{"elapsed_s", elapsed_s}, {"frames_per_s", fps}}).dump(2) + "\n");
  WriteTextFile(folder_ / "summary.txt", text);
  s["text"] = text + fmt::format("{:.1f} frames/s\n", fps);
  return s;
}

}  // namespace ratsim
