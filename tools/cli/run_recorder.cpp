#include "cli/run_recorder.h"

#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include <fmt/format.h>

#include "common/sanitizers.h"
#include "common/tum_line.h"
#include "ratsim/geometry/angles.h"
#include "ratsim/geometry/pose.h"
#include "ratsim/text/number_text.h"
#include "report/map_plot.h"
#include "ratslam/sad.h"

namespace ratsim {
namespace {

using nlohmann::json;

const char* kFramesHeader =
    "frame,timestamp_s,image,corrupted,frame_difference,vo_valid,vo_translation_m,"
    "vo_rotation_rad,vo_texture_a,vo_texture_b,vo_flat_a,vo_flat_b,odometry_translation_m,"
    "odometry_rotation_rad,external_odometry,template_id,"
    "template_learnt,template_score,template_threshold,best_template_id,shift_x_px,shift_y_px,"
    "pc_x,pc_y,pc_th,experience_id,experience_created,map_x_m,map_y_m,map_th_rad,templates,"
    "experiences,links,gt_x_m,gt_y_m,gt_yaw_rad,recall_error_m";

std::string FrameRow(const ratslam::FrameResult& r, const std::string& image,
                     const std::optional<PlanarTruth>& gt, double recall_error) {
  return fmt::format(
      "{},{},{},{:d},{},{:d},{},{},{},{},{:d},{:d},{},{},{:d},{},{:d},{},{},{},{},{},{},{},{},{},"
      "{:d},{},{},{},{},{},{},{},{},{},{}",
      r.frame, ExactNumber(r.timestamp_s), image, r.corrupted, ExactNumber(r.frame_difference),
      r.vo_valid, ExactNumber(r.vo.translation_m), ExactNumber(r.vo.rotation_rad),
      ExactNumber(r.vo_texture_a), ExactNumber(r.vo_texture_b), r.vo_flat_a, r.vo_flat_b,
      ExactNumber(r.odometry.translation_m), ExactNumber(r.odometry.rotation_rad),
      r.external_odometry, r.view.id, r.view.learnt, ExactNumber(r.view.score),
      ExactNumber(r.view.threshold), r.view.best_id, r.view.shift_x_px, r.view.shift_y_px,
      ExactNumber(r.pose_cells.x), ExactNumber(r.pose_cells.y), ExactNumber(r.pose_cells.th),
      r.experience_id, r.experience_created, ExactNumber(r.map_x_m), ExactNumber(r.map_y_m),
      ExactNumber(r.map_th_rad), r.templates, r.experiences, r.links,
      gt ? ExactNumber(gt->x_m) : "", gt ? ExactNumber(gt->y_m) : "",
      gt ? ExactNumber(gt->yaw_rad) : "",
      std::isnan(recall_error) ? "" : ExactNumber(recall_error));
}

json MapJson(const ratslam::ExperienceMap& map) {
  json exps = json::array();
  for (int i = 0; i < map.size(); ++i) {
    const auto& e = map.experience(i);
    exps.push_back({{"id", i}, {"x_m", e.x_m}, {"y_m", e.y_m}, {"th_rad", e.th_rad},
                    {"template_id", e.template_id},
                    {"pose_cells", {e.pose_cells.x, e.pose_cells.y, e.pose_cells.th}}});
  }
  json links = json::array();
  for (const auto& l : map.links()) {
    links.push_back({{"from", l.from}, {"to", l.to}, {"distance_m", l.distance_m},
                     {"heading_rad", l.heading_rad}, {"facing_rad", l.facing_rad}});
  }
  return {{"experiences", exps}, {"links", links}, {"current", map.current()}};
}

std::string ShareOrDash(double v) { return std::isnan(v) ? std::string("-") : fmt::format("{:.3f}", v); }

}  // namespace

std::string CoverageText(const scenarios::CoverageResult& c) {
  return fmt::format("coverage: {} frames delivered, {} lost ({} of them revisits); over all frames, lost "
                     "revisits as misses: recall {}, loop-closure recall {} (metrics.json coverage)\n",
                     c.frames_delivered, c.frames_lost, c.lost_revisit_frames, ShareOrDash(c.recall_all_frames),
                     ShareOrDash(c.loop_closure_recall_all_frames));
}

RunRecorder::RunRecorder(const RunFolder& folder, const scenarios::EvaluationConfig& evaluation,
                         std::vector<std::string> extra_columns)
    : folder_(folder),
      evaluation_(evaluation),
      extra_columns_(extra_columns.size()) {
  frames_.open(folder / "frames.csv", std::ios::binary);
  trajectory_.open(folder / "trajectory.txt", std::ios::binary);
  frames_ << kFramesHeader;
  for (const auto& c : extra_columns) frames_ << "," << c;
  frames_ << "\n";
  trajectory_ << "# timestamp tx ty tz qx qy qz qw (experience-map estimate)\n";
}

namespace {
// Resident set size of this process, MB (/proc/self/statm's second field, in pages).
double ResidentMb() {
  std::ifstream statm("/proc/self/statm");
  double pages_total = 0, pages_resident = 0;
  statm >> pages_total >> pages_resident;
  return pages_resident * static_cast<double>(sysconf(_SC_PAGESIZE)) / 1e6;
}

// Heap bytes in use (malloc's arenas and its mmapped blocks), MB: unlike the resident set, it
// does not hide growth in pages an earlier free left resident, nor count those pages. Under a
// sanitiser malloc is the sanitiser's, and glibc's mallinfo2 reads zero: ask the sanitiser.
double HeapInUseMb() {
#if defined(RATSIM_UNDER_ASAN) || defined(RATSIM_UNDER_TSAN)
  return static_cast<double>(__sanitizer_get_current_allocated_bytes()) / 1e6;
#else
  const struct mallinfo2 m = mallinfo2();
  return static_cast<double>(m.uordblks + m.hblkhd) / 1e6;
#endif
}

// CPU time of the whole process, all threads, ms.
double ProcessCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}
}  // namespace

void RunRecorder::EnableProfile() {
  profile_ = true;
  last_frame_ = std::chrono::steady_clock::now();
  cpu_at_add_ms_ = cpu_at_recorded_ms_ = ProcessCpuMs();
}

void RunRecorder::MarkArrived() {
  if (profile_) cpu_at_arrived_ms_ = ProcessCpuMs();
}

void RunRecorder::MarkRecorded() {
  if (profile_) cpu_at_recorded_ms_ = ProcessCpuMs();
}

void RunRecorder::Add(const ratslam::FrameResult& r, const std::string& image,
                      const std::optional<PlanarTruth>& gt, const std::vector<std::string>& extra,
                      int pass) {
  if (extra.size() != extra_columns_) throw std::logic_error("RunRecorder: extra column count");
  std::optional<scenarios::TruthPose> truth;
  if (gt) truth = scenarios::TruthPose{gt->x_m, gt->y_m, gt->yaw_rad};
  if (keep_records_) {
    records_.push_back(scenarios::ToFrameRecord(r, truth, pass));
    records_.back().scored = scored_;
  }
  if (keep_records_ && r.experience_created) {  // for the recorder's own evaluation
    if (created_frames_.size() <= static_cast<size_t>(r.experience_id)) {
      created_frames_.resize(static_cast<size_t>(r.experience_id) + 1, -1);
    }
    created_frames_[static_cast<size_t>(r.experience_id)] = r.frame;
  }
  double recall_error = std::nan("");
  corrupted_ += r.corrupted;
  vo_flat_frames_ += r.vo_flat_a || r.vo_flat_b;
  vo_flat_a_ += r.vo_flat_a;
  vo_flat_b_ += r.vo_flat_b;
  if (!r.corrupted && r.view.learnt) {
    ++learnt_;
    if (gt) learnt_at_[r.view.id] = {gt->x_m, gt->y_m};
  } else if (!r.corrupted) {
    ++recalled_;
    auto it = learnt_at_.find(r.view.id);
    if (gt && it != learnt_at_.end()) {
      recall_error = std::hypot(gt->x_m - it->second[0], gt->y_m - it->second[1]);
      error_sum_ += recall_error;
      (recall_error <= evaluation_.er_distance_m ? tp_ : fp_) += 1;
    }
  }
  if (gt) {
    truth_path_.push_back({gt->x_m, gt->y_m});
    if (r.experience_created) exp_truth_[r.experience_id] = {gt->x_m, gt->y_m};
    if (!truth_file_.is_open()) {
      truth_file_.open(folder_ / "groundtruth.txt", std::ios::binary);
      truth_file_ << "# timestamp tx ty tz qx qy qz qw (ground truth, planar)\n";
    }
    truth_file_ << TumLine(r.timestamp_s, gt->x_m, gt->y_m, gt->yaw_rad);
  }
  frames_ << FrameRow(r, image, gt, recall_error);
  for (const auto& v : extra) frames_ << "," << v;
  frames_ << "\n";
  trajectory_ << TumLine(r.timestamp_s, r.map_x_m, r.map_y_m, r.map_th_rad);
  if (r.experience_id >= 0) {
    const double dx = r.map_x_m - r.experience_x_m, dy = r.map_y_m - r.experience_y_m;
    const double c = std::cos(r.experience_th_rad), s = std::sin(r.experience_th_rad);
    anchors_.push_back({r.experience_id, r.timestamp_s, c * dx + s * dy, -s * dx + c * dy,
                        r.map_th_rad - r.experience_th_rad});
  } else {
    anchors_.push_back({-1, r.timestamp_s, r.map_x_m, r.map_y_m, r.map_th_rad});
  }
  ++n_;
  if (profile_) {
    const auto now = std::chrono::steady_clock::now();
    const double cpu = ProcessCpuMs();
    // Without a mark since the previous frame, the source's part is unknown: all of it counts as SLAM's.
    const double arrived = cpu_at_arrived_ms_ >= cpu_at_recorded_ms_ ? cpu_at_arrived_ms_ : cpu_at_recorded_ms_;
    profile_rows_.push_back({std::chrono::duration<double, std::milli>(now - last_frame_).count(), ResidentMb(),
                             r.templates, r.experiences, r.links, cpu - cpu_at_add_ms_,
                             arrived - cpu_at_recorded_ms_, cpu - arrived, r.cpu_ms, HeapInUseMb()});
    last_frame_ = now;
    cpu_at_add_ms_ = cpu;
    cpu_at_recorded_ms_ = ProcessCpuMs();
  }
}

// Per-frame classes of the papers' rules, known only once the whole run is seen.
void RunRecorder::WriteFrameClasses(const scenarios::EvaluationResult& m,
                                    const std::vector<scenarios::FrameRecord>& frames) const {
  std::string text = "frame,pr_class,er_class,scored\n";
  for (size_t i = 0; i < frames.size(); ++i) {
    text += fmt::format("{},{},{},{:d}\n", frames[i].frame, scenarios::ToString(m.precision_recall.frames[i]),
                        scenarios::ToString(m.error_recall.frames[i]), frames[i].scored);
  }
  WriteTextFile(folder_ / "frame_classes.csv", text);
}

void RunRecorder::CloseStreams() {
  frames_.close();
  trajectory_.close();
  if (truth_file_.is_open()) truth_file_.close();
  if (!frames_ || !trajectory_ || !truth_file_.good()) {
    throw std::runtime_error("cannot write frames.csv / trajectory.txt / groundtruth.txt");
  }
}

// trajectory_final.txt: every frame's pose read from the final (relaxed) map, its experience's
// final pose composed with the frame's offset from it: the estimate after loop closure, which
// evo and rpg_trajectory_evaluation compare (trajectory.txt is the online one).
void RunRecorder::WriteFinalTrajectory(const ratslam::ExperienceMap& map) const {
  std::string text = "# timestamp tx ty tz qx qy qz qw (experience map after relaxation, planar)\n";
  for (const MapAnchor& a : anchors_) {
    if (a.experience < 0) {
      text += TumLine(a.timestamp_s, a.x_m, a.y_m, a.th_rad);
      continue;
    }
    const ratslam::Experience& e = map.experience(a.experience);
    // map_from_frame = map_from_experience * experience_from_frame (the anchor).
    const geometry::Pose2 m = geometry::Compose(geometry::Pose2{e.x_m, e.y_m, e.th_rad},
                                                geometry::Pose2{a.x_m, a.y_m, a.th_rad});
    text += TumLine(a.timestamp_s, m.x_m, m.y_m, m.yaw_rad);
  }
  WriteTextFile(folder_ / "trajectory_final.txt", text);
}

// experience_map.json and experience_map.png; returns the map's alignment onto the truth.
Similarity2 RunRecorder::WriteExperienceMap(const ratslam::ExperienceMap& map) const {
  WriteTextFile(folder_ / "experience_map.json", MapJson(map).dump(1) + "\n");
  // Experiences are placed on the ground truth by the similarity that best maps their final
  // (relaxed) map positions onto where the vehicle truly was when each was made.
  std::vector<std::array<double, 2>> exp_map_pts, exp_truth_pts;
  for (const auto& [id, where] : exp_truth_) {
    exp_map_pts.push_back({map.experience(id).x_m, map.experience(id).y_m});
    exp_truth_pts.push_back(where);
  }
  const Similarity2 align = FitSimilarity(exp_map_pts, exp_truth_pts);
  DrawExperienceMap(map, align, truth_path_, folder_ / "experience_map.png");
  return align;
}

void RunRecorder::SaveState(const ratslam::Pipeline& pipeline) const {
  std::ofstream state(folder_ / "map_state.bin", std::ios::binary);
  pipeline.Save(state);
  state.close();
  if (!state) throw std::runtime_error("cannot write map_state.bin");
}

// The counts, and with ground truth the recall evaluation against the recall tolerance.
void RunRecorder::AddCounts(const ratslam::Pipeline& pipeline, const Similarity2& align,
                            json* summary) const {
  json& s = *summary;
  const auto& map = pipeline.experience_map();
  s["frames"] = n_;
  s["corrupted_frames"] = corrupted_;
  // The visual odometry's texture test: frames with a patch too flat to track.
  s["odometry_flat_frames"] = vo_flat_frames_;
  s["odometry_flat_yaw_patch"] = vo_flat_a_;
  s["odometry_flat_speed_patch"] = vo_flat_b_;
  s["templates_learnt"] = learnt_;
  s["frames_recalled"] = recalled_;
  s["templates"] = pipeline.templates().size();
  s["experiences"] = map.size();
  s["links"] = map.links().size();
  // Relaxation's work: passes run, and passes skipped on a settled map (experience_map.settle_tolerance).
  s["relax_passes"] = map.relax_passes();
  s["relax_passes_skipped"] = map.relax_passes_skipped();
  // Frames whose relaxation the link budget cut short (experience_map.max_link_updates).
  s["relax_frames_limited"] = map.relax_frames_limited();
  s["sad_kernel"] = ratslam::SadKernelName();
  if (truth_path_.empty()) return;
  json e;
  e["tolerance_m"] = evaluation_.er_distance_m;
  e["recalls_true"] = tp_;
  e["recalls_false"] = fp_;
  e["recall_precision"] = tp_ + fp_ > 0 ? json(double(tp_) / double(tp_ + fp_)) : json(nullptr);
  e["mean_recall_error_m"] = tp_ + fp_ > 0 ? json(error_sum_ / double(tp_ + fp_)) : json(nullptr);
  e["map_alignment"] = {{"scale", align.scale}, {"angle_rad", align.angle_rad}};
  s["evaluation"] = e;
}

// The papers' evaluation against the ground truth (docs/evaluation.md): metrics.json and
// frame_classes.csv.
scenarios::EvaluationResult RunRecorder::WriteMetrics(const ratslam::ExperienceMap& map,
                                                     const scenarios::RunResult* runner,
                                                     const std::vector<scenarios::FrameRecord>& frames) {
  scenarios::EvaluationResult metrics;
  if (runner) {  // the runner scored the same frames against the same map
    if (!runner->metrics.evaluation) throw std::logic_error("RunRecorder: the runner has no evaluation");
    metrics = *runner->metrics.evaluation;
  } else {
    metrics = scenarios::Evaluate(records_, scenarios::ToMapRecord(map, created_frames_), evaluation_);
    metrics.coverage = scenarios::EvaluateCoverage(records_, lost_, metrics);
  }
  metrics_ = scenarios::ToJson(metrics);
  WriteTextFile(folder_ / "metrics.json", metrics_.dump(2) + "\n");
  WriteFrameClasses(metrics, frames);
  return metrics;
}

// profile.csv; returns timing.json's "profile": peak memory and the map's heap bytes.
json RunRecorder::WriteProfile(const ratslam::Pipeline& pipeline,
                               const std::vector<scenarios::FrameRecord>& frames) const {
  const auto& map = pipeline.experience_map();
  // The first six columns as before the CPU times were added; every CPU time in ms.
  std::string csv =
      "frame,wall_ms,rss_mb,templates,experiences,links,cpu_ms,sim_cpu_ms,slam_cpu_ms,"
      "view_prepare_cpu_ms,match_cpu_ms,odometry_cpu_ms,pose_cells_cpu_ms,map_cpu_ms,heap_mb\n";
  double peak = 0;
  for (size_t i = 0; i < profile_rows_.size(); ++i) {
    const ProfileRow& p = profile_rows_[i];
    const ratslam::FrameResult::StageCpuMs& st = p.stages;
    csv += fmt::format("{},{:.3f},{:.2f},{},{},{},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.6f}\n",
                       frames[i].frame, p.wall_ms, p.rss_mb, p.templates, p.experiences, p.links, p.cpu_ms,
                       p.sim_cpu_ms, p.slam_cpu_ms, st.view_prepare, st.view_match, st.odometry, st.pose_cells,
                       st.map, p.heap_mb);
    peak = std::max(peak, p.rss_mb);
  }
  WriteTextFile(folder_ / "profile.csv", csv);
  const size_t template_bytes = pipeline.templates().MemoryBytes(), map_bytes = map.MemoryBytes();
  const int templates = pipeline.templates().size();
  return {
      {"peak_rss_mb", peak},
      {"template_bytes", template_bytes},
      {"bytes_per_template", templates > 0 ? json(double(template_bytes) / templates) : json(nullptr)},
      {"experience_map_bytes", map_bytes},
      {"bytes_per_experience", map.size() > 0 ? json(double(map_bytes) / map.size()) : json(nullptr)},
      // What the recorder keeps per frame until Finish(): the frame record (unless the runner
      // keeps it), the truth point, the map anchor and the profile row; and what the caller (the
      // runner) said it keeps.
      {"recorder_bytes_per_frame", (keep_records_ ? sizeof(scenarios::FrameRecord) : 0) +
                                       sizeof(std::array<double, 2>) + sizeof(MapAnchor) + sizeof(ProfileRow)},
      {"runner_bytes_per_frame", runner_bytes_per_frame_}};
}

// summary.txt's text (reproducible: no timing).
std::string RunRecorder::SummaryText(const ratslam::ExperienceMap& map,
                                     const std::optional<scenarios::EvaluationResult>& metrics) const {
  std::string text = fmt::format(
      "frames {}  corrupted {}  templates learnt {}  frames recalled {}  experiences {}  links {}\n",
      n_, corrupted_, learnt_, recalled_, map.size(), map.links().size());
  text += fmt::format("visual odometry: {} frames with a patch too flat to track (yaw patch {}, speed patch {})\n",
                      vo_flat_frames_, vo_flat_a_, vo_flat_b_);
  if (!truth_path_.empty() && tp_ + fp_ > 0) {
    text += fmt::format("recalls within {} m of where the template was learnt: {}/{} ({:.1f} %), "
                        "mean recall error {:.2f} m\n",
                        evaluation_.er_distance_m, tp_, tp_ + fp_, 100.0 * double(tp_) / double(tp_ + fp_),
                        error_sum_ / double(tp_ + fp_));
  }
  if (metrics) {
    const auto& pr = metrics->precision_recall.counts;
    text += fmt::format(
        "precision {:.3f}  recall {:.3f} (Milford & Wyeth 2010 rule, {:g} m / {:g} deg); loop-closure recall "
        "{:.3f}; map error {:.2f} m RMS after alignment (metrics.json)\n",
        pr.precision(), pr.recall(), evaluation_.pr_distance_m,
        evaluation_.pr_heading_rad * 180 / geometry::kPi, metrics->loop_closure.recall,
        metrics->map ? metrics->map->rms_error_m : std::nan(""));
    text += CoverageText(*metrics->coverage);
  }
  return text;
}

json RunRecorder::Finish(const ratslam::Pipeline& pipeline, json s, bool save_state,
                         double elapsed_s, const scenarios::RunResult* runner) {
  if (keep_records_ == (runner != nullptr)) {
    throw std::logic_error("RunRecorder: Finish needs the runner's result exactly after use_runner_records()");
  }
  if (runner && static_cast<std::int64_t>(runner->records.size()) != n_) {
    throw std::logic_error("RunRecorder: the runner's records are not the frames added");
  }
  const std::vector<scenarios::FrameRecord>& frames = runner ? runner->records : records_;
  CloseStreams();
  const auto& map = pipeline.experience_map();
  const Similarity2 align = WriteExperienceMap(map);
  WriteFinalTrajectory(map);
  if (save_state) SaveState(pipeline);
  AddCounts(pipeline, align, &s);
  std::optional<scenarios::EvaluationResult> metrics;
  if (!truth_path_.empty()) metrics = WriteMetrics(map, runner, frames);
  const double fps = elapsed_s > 0 ? static_cast<double>(n_) / elapsed_s : 0.0;
  // Timing varies run to run; it is kept apart so every other byte is reproducible.
  json timing = {{"elapsed_s", elapsed_s}, {"frames_per_s", fps}};
  if (profile_) timing["profile"] = WriteProfile(pipeline, frames);
  WriteTextFile(folder_ / "summary.json", s.dump(2) + "\n");
  WriteTextFile(folder_ / "timing.json", timing.dump(2) + "\n");
  const std::string text = SummaryText(map, metrics);
  // The frame rate goes to the terminal, not into summary.txt (which is reproducible).
  WriteTextFile(folder_ / "summary.txt", text);
  s["text"] = text + fmt::format("{:.1f} frames/s\n", fps);
  return s;
}

}  // namespace ratsim
