#include "cli/replay.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <map>

#include <fmt/format.h>

#include "common/errors.h"
#include "report/map_plot.h"
#include "common/progress.h"
#include "cli/run_recorder.h"
#include "datasets/sequence.h"
#include "ratslam/io/params_json.h"
#include "ratslam/pipeline.h"
#include "ratslam/sad.h"

namespace ratsim {
namespace {

using nlohmann::json;

}  // namespace

ratslam::PipelineParams ResolveParams(const ReplayOptions& o) {
  ratslam::PipelineParams params;
  try {
    params = ratslam::PresetByName(o.preset);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("--preset: ") + e.what());
  }
  for (const auto& file : o.params_files) {
    try {
      ratslam::ApplyJson(ratslam::ReadJsonFile(file.string()), &params, file.string());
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
  if (o.tolerance_m && !(*o.tolerance_m > 0)) throw InputError("--tolerance: must be > 0 metres");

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
  scenarios::EvaluationConfig evaluation = scenarios::AerialConfig();
  std::string evaluation_source;
  if (seq.evaluation() && !o.tolerance_m) {
    // A ratsim export: scored by the rule its scenario was scored by live.
    evaluation = *seq.evaluation();
    evaluation_source = (seq.input() / "evaluation.json").string();
  } else {
    // Seed 000's rule by default (5 m, heading ignored); --tolerance sets the distance.
    const double tolerance_m = o.tolerance_m.value_or(5.0);
    evaluation.er_distance_m = evaluation.pr_distance_m = tolerance_m;
    // Without laps a place counts as revisited when the truth path has gone at least four
    // tolerances away since, and a loop closure needs 10 s between.
    evaluation.revisit_gap_s = 0;
    evaluation.revisit_gap_path_m = 4 * tolerance_m;
    evaluation.loop_gap_s = 10;
  }
  // A ratsim export's laps (timeline.csv) are the passes, as in the live run.
  const std::vector<int>& passes = seq.passes();
  RunRecorder recorder(folder, evaluation);
  if (o.profile) recorder.EnableProfile();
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
  int64_t n = 0;
  bool interrupted = false;
  while ((o.max_frames < 0 || n < o.max_frames) && seq.Next(&image, &t, &name)) {
    if (o.stop && o.stop->load()) {
      interrupted = true;
      break;
    }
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
    std::optional<PlanarTruth> gt;
    if (!truth.empty()) {
      if (auto p = InterpolatePose(truth, in.timestamp_s, kMaxTruthGapS)) {
        gt = PlanarTruth{p->x, p->y, p->Yaw()};
      }
    } else if (!seq.frame_truth().empty()) {
      // A dataset folder's own ground truth, associated with each image by nearest timestamp.
      if (const auto& p = seq.frame_truth()[n]) gt = PlanarTruth{p->x, p->y, p->Yaw()};
    }
    recorder.Add(r, name, gt, {}, passes.empty() ? -1 : passes[static_cast<size_t>(n)]);
    ++n;
    progress.Update(n);
  }
  progress.Finish();
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (n == 0) throw InputError(o.input.string() + ": no frames");

  // 3. Map, picture, state, summary.
  json s;
  s["input"] = o.input_label.empty() ? o.input.string() : o.input_label;
  if (seq.format() == "tum_rgbd" || seq.format() == "euroc" || seq.format() == "kitti") {
    s["input_format"] = seq.format();
    if (!o.groundtruth && !seq.frame_truth().empty()) s["groundtruth"] = seq.truth_file().string();
  }
  if (!evaluation_source.empty()) s["evaluation_rule"] = evaluation_source;
  if (!passes.empty()) s["passes"] = "timeline.csv laps";
  s["command"] = o.command_line;
  s["preset"] = params.preset;
  s["interrupted"] = interrupted;
  json out = recorder.Finish(*pipeline, s, o.save_state, elapsed);
  if (interrupted) out["text"] = "interrupted: " + out["text"].get<std::string>();
  return out;
}

}  // namespace ratsim
