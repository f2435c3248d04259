#include "cli/replay.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <map>

#include <fmt/format.h>

#include "cli/errors.h"
#include "cli/map_plot.h"
#include "cli/progress.h"
#include "cli/sequence.h"
#include "ratslam/io/params_json.h"
#include "ratslam/pipeline.h"
#include "ratslam/sad.h"

namespace ratsim {
namespace {

using nlohmann::json;

// Shortest round-trip representation, the same bytes on every run.
std::string Num(double v) {
  if (std::isnan(v)) return "nan";
  return fmt::format("{}", v);
}

const char* kFramesHeader =
    "frame,timestamp_s,image,corrupted,frame_difference,vo_valid,vo_translation_m,"
    "vo_rotation_rad,odometry_translation_m,odometry_rotation_rad,external_odometry,template_id,"
    "template_learnt,template_score,template_threshold,best_template_id,shift_x_px,shift_y_px,"
    "pc_x,pc_y,pc_th,experience_id,experience_created,map_x_m,map_y_m,map_th_rad,templates,"
    "experiences,links,gt_x_m,gt_y_m,gt_yaw_rad,recall_error_m";

std::string FrameRow(const ratslam::FrameResult& r, const std::string& image,
                     const std::optional<PoseStamped>& gt, double recall_error) {
  return fmt::format(
      "{},{},{},{:d},{},{:d},{},{},{},{},{:d},{},{:d},{},{},{},{},{},{},{},{},{},{:d},{},{},{},{},{},{},"
      "{},{},{},{}\n",
      r.frame, Num(r.timestamp_s), image, r.corrupted, Num(r.frame_difference), r.vo_valid,
      Num(r.vo.translation_m), Num(r.vo.rotation_rad), Num(r.odometry.translation_m),
      Num(r.odometry.rotation_rad), r.external_odometry, r.view.id, r.view.learnt,
      Num(r.view.score), Num(r.view.threshold), r.view.best_id, r.view.shift_x_px,
      r.view.shift_y_px, Num(r.pose_cells.x), Num(r.pose_cells.y), Num(r.pose_cells.th),
      r.experience_id, r.experience_created, Num(r.map_x_m), Num(r.map_y_m), Num(r.map_th_rad),
      r.templates, r.experiences, r.links, gt ? Num(gt->x) : "", gt ? Num(gt->y) : "",
      gt ? Num(gt->Yaw()) : "", std::isnan(recall_error) ? "" : Num(recall_error));
}

// TUM line for a planar pose.
std::string TumLine(double t, double x, double y, double yaw) {
  return fmt::format("{} {} {} 0 0 0 {} {}\n", Num(t), Num(x), Num(y), Num(std::sin(yaw / 2)),
                     Num(std::cos(yaw / 2)));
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

}  // namespace

ratslam::PipelineParams ResolveParams(const ReplayOptions& o) {
  ratslam::PipelineParams params;
  try {
    params = ratslam::PresetByName(o.preset);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("--preset: ") + e.what());
  }
  for (const auto& file : o.params_files) {
    std::ifstream in(file);
    if (!in) throw InputError(file.string() + ": cannot open");
    json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded()) throw InputError(file.string() + ": not valid JSON");
    try {
      ratslam::ApplyJson(j, &params, file.string());
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
  }
  for (const auto& s : o.overrides) {
    try {
      ratslam::ApplyOverride(s, &params);
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
  }
  return params;
}

json RunReplay(const ReplayOptions& o, const RunFolder& folder) {
  // 1. Check every input before any work.
  ImageSequence seq = ImageSequence::Open(o.input, o.rate_hz);
  std::vector<OdometryRow> odometry;
  if (o.odometry) {
    odometry = ReadOdometryCsv(*o.odometry);
    if (seq.size() >= 0 && static_cast<int64_t>(odometry.size()) != seq.size()) {
      throw InputError(fmt::format("{}: {} rows but the sequence has {} frames",
                                   o.odometry->string(), odometry.size(), seq.size()));
    }
  }
  std::vector<PoseStamped> truth;
  if (o.groundtruth) truth = ReadTumTrajectory(*o.groundtruth);
  if (!(o.tolerance_m > 0)) throw InputError("--tolerance: must be > 0 metres");

  ratslam::PipelineParams params = ResolveParams(o);
  std::optional<ratslam::Pipeline> pipeline;
  if (o.load_state) {
    std::ifstream in(*o.load_state, std::ios::binary);
    if (!in) throw InputError(o.load_state->string() + ": cannot open");
    try {
      pipeline.emplace(ratslam::Pipeline::Load(in));
    } catch (const std::exception& e) {
      throw InputError(o.load_state->string() + ": " + e.what());
    }
    if (!o.params_files.empty() || !o.overrides.empty()) {
      throw InputError("--load-state: the saved map carries its parameters; drop --params/--set");
    }
    params = pipeline->params();
  } else {
    pipeline.emplace(params);
  }
  WriteTextFile(folder / "params.json", ratslam::ToJson(params).dump(2) + "\n");

  // 2. Frame loop, streaming per-frame rows.
  std::ofstream frames(folder / "frames.csv", std::ios::binary);
  std::ofstream trajectory(folder / "trajectory.txt", std::ios::binary);
  frames << kFramesHeader << "\n";
  trajectory << "# timestamp tx ty tz qx qy qz qw (experience-map estimate)\n";
  // Ground truth where each template was learnt, for the recall error of seed 000.
  std::map<int, std::array<double, 2>> learnt_at;
  std::vector<std::array<double, 2>> truth_path;
  std::map<int, std::array<double, 2>> exp_truth;  // where the vehicle was when each was made
  int64_t n = 0, corrupted = 0, learnt = 0, recalled = 0, tp = 0, fp = 0;
  double error_sum = 0;
  // A frame further than this from every ground-truth sample has no ground truth (GPS-like
  // truth at 1 Hz still interpolates).
  constexpr double kMaxTruthGapS = 1.0;
  const int64_t total = o.max_frames >= 0 && (seq.size() < 0 || o.max_frames < seq.size())
                            ? o.max_frames : seq.size();
  Progress progress("replay", total, o.quiet);
  const auto start = std::chrono::steady_clock::now();
  cv::Mat image;
  double t = 0;
  std::string name;
  while ((o.max_frames < 0 || n < o.max_frames) && seq.Next(&image, &t, &name)) {
    ratslam::FrameInput in;
    in.image = image;
    in.timestamp_s = t;
    if (o.odometry) {
      if (n >= static_cast<int64_t>(odometry.size())) {
        throw InputError(fmt::format("{}: fewer rows than frames", o.odometry->string()));
      }
      in.timestamp_s = odometry[n].timestamp_s;
      in.odometry = odometry[n].odometry;
    }
    ratslam::FrameResult r;
    try {
      r = pipeline->Process(in);
    } catch (const std::invalid_argument& e) {
      throw InputError(name + ": " + e.what());
    }
    std::optional<PoseStamped> gt;
    if (!truth.empty()) gt = InterpolatePose(truth, in.timestamp_s, kMaxTruthGapS);
    double recall_error = std::nan("");
    corrupted += r.corrupted;
    if (!r.corrupted && r.view.learnt) {
      ++learnt;
      if (gt) learnt_at[r.view.id] = {gt->x, gt->y};
    } else if (!r.corrupted) {
      ++recalled;
      auto it = learnt_at.find(r.view.id);
      if (gt && it != learnt_at.end()) {
        recall_error = std::hypot(gt->x - it->second[0], gt->y - it->second[1]);
        error_sum += recall_error;
        (recall_error <= o.tolerance_m ? tp : fp) += 1;
      }
    }
    if (gt) truth_path.push_back({gt->x, gt->y});
    if (gt && r.experience_created) exp_truth[r.experience_id] = {gt->x, gt->y};
    frames << FrameRow(r, name, gt, recall_error);
    trajectory << TumLine(r.timestamp_s, r.map_x_m, r.map_y_m, r.map_th_rad);
    ++n;
    progress.Update(n);
  }
  progress.Finish();
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  frames.close();
  trajectory.close();
  if (!frames || !trajectory) throw std::runtime_error("cannot write frames.csv / trajectory.txt");
  if (n == 0) throw InputError(o.input.string() + ": no frames");

  // 3. Map, picture, state, summary.
  const auto& map = pipeline->experience_map();
  WriteTextFile(folder / "experience_map.json", MapJson(map).dump(1) + "\n");
  // Experiences are placed on the ground truth by the similarity that best maps their final
  // (relaxed) map positions onto where the vehicle truly was when each was made.
  std::vector<std::array<double, 2>> exp_map_pts, exp_truth_pts;
  for (const auto& [id, where] : exp_truth) {
    exp_map_pts.push_back({map.experience(id).x_m, map.experience(id).y_m});
    exp_truth_pts.push_back(where);
  }
  const Similarity2 align = FitSimilarity(exp_map_pts, exp_truth_pts);
  DrawExperienceMap(map, align, truth_path, folder / "experience_map.png");
  if (o.save_state) {
    std::ofstream state(folder / "map_state.bin", std::ios::binary);
    pipeline->Save(state);
    state.close();
    if (!state) throw std::runtime_error("cannot write map_state.bin");
  }
  json s;
  s["input"] = o.input_label.empty() ? o.input.string() : o.input_label;
  s["command"] = o.command_line;
  s["preset"] = params.preset;
  s["frames"] = n;
  s["corrupted_frames"] = corrupted;
  s["templates_learnt"] = learnt;
  s["frames_recalled"] = recalled;
  s["templates"] = pipeline->templates().size();
  s["experiences"] = map.size();
  s["links"] = map.links().size();
  s["sad_kernel"] = ratslam::SadKernelName();
  if (!truth.empty()) {
    json e;
    e["tolerance_m"] = o.tolerance_m;
    e["recalls_true"] = tp;
    e["recalls_false"] = fp;
    e["recall_precision"] = tp + fp > 0 ? json(double(tp) / double(tp + fp)) : json(nullptr);
    e["mean_recall_error_m"] = tp + fp > 0 ? json(error_sum / double(tp + fp)) : json(nullptr);
    e["map_alignment"] = {{"scale", align.scale}, {"angle_rad", align.angle_rad}};
    s["evaluation"] = e;
  }
  // Timing varies run to run; it is kept apart so every other byte is reproducible.
  json timing = {{"elapsed_s", elapsed}, {"frames_per_s", elapsed > 0 ? n / elapsed : 0.0}};
  WriteTextFile(folder / "summary.json", s.dump(2) + "\n");
  WriteTextFile(folder / "timing.json", timing.dump(2) + "\n");
  std::string text = fmt::format(
      "frames {}  corrupted {}  templates learnt {}  frames recalled {}  experiences {}  links {}\n",
      n, corrupted, learnt, recalled, map.size(), map.links().size());
  if (!truth.empty() && tp + fp > 0) {
    text += fmt::format("recalls within {} m of where the template was learnt: {}/{} ({:.1f} %), "
                        "mean recall error {:.2f} m\n",
                        o.tolerance_m, tp, tp + fp, 100.0 * tp / (tp + fp), error_sum / (tp + fp));
  }
  text += fmt::format("{:.1f} frames/s\n", elapsed > 0 ? n / elapsed : 0.0);
  WriteTextFile(folder / "summary.txt", text);
  s["text"] = text;
  return s;
}

}  // namespace ratsim
