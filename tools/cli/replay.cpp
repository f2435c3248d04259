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

// Where per-frame odometry comes from, for errors ("": visual odometry).
std::string OdometrySource(const ReplayOptions& o) {
  if (o.odometry) return o.odometry->string();
  return o.odometry_topic.empty() ? "" : o.input.string() + ": topic " + o.odometry_topic;
}

// Odometry rows, one per frame when the sequence's length is known.
std::vector<OdometryRow> ReadOdometry(const ReplayOptions& o, const ImageSequence& seq) {
  std::vector<OdometryRow> odometry;
  if (o.odometry && !o.odometry_topic.empty()) {
    throw InputError("--odometry and --odometry-topic: give one of them");
  }
  if (!o.odometry_topic.empty()) return seq.topic_odometry();  // one row per image
  if (!o.odometry) return odometry;
  odometry = ReadOdometryCsv(*o.odometry);
  if (seq.size() >= 0 && static_cast<int64_t>(odometry.size()) != seq.size()) {
    throw InputError(fmt::format("{}: {} rows but the sequence has {} frames",
                                 o.odometry->string(), odometry.size(), seq.size()));
  }
  return odometry;
}

// A saved map state (which carries its parameters: *params becomes them) or a new pipeline.
void MakePipeline(const ReplayOptions& o, ratslam::PipelineParams* params,
                  std::optional<ratslam::Pipeline>* pipeline) {
  if (!o.load_state) {
    pipeline->emplace(*params);
    return;
  }
  std::ifstream in(*o.load_state, std::ios::binary);
  if (!in) throw InputError(o.load_state->string() + ": cannot open");
  try {
    pipeline->emplace(ratslam::Pipeline::Load(in));
  } catch (const std::exception& e) {
    throw InputError(o.load_state->string() + ": " + e.what());
  }
  if (!o.params_files.empty() || !o.overrides.empty()) {
    throw InputError("--load-state: the saved map carries its parameters; drop --params/--set");
  }
  *params = (*pipeline)->params();
}

// The scoring rule; *source names the file it came from ("": the default rule).
scenarios::EvaluationConfig ChooseEvaluation(const ReplayOptions& o, const ImageSequence& seq,
                                             std::string* source) {
  scenarios::EvaluationConfig evaluation = scenarios::AerialConfig();
  if (seq.evaluation() && !o.tolerance_m) {
    // A ratsim export: scored by the rule its scenario was scored by live.
    evaluation = *seq.evaluation();
    *source = (seq.root() / "evaluation.json").string();
  } else {
    // Milford et al. 2011's rule by default (5 m, heading ignored); --tolerance sets the distance.
    const double tolerance_m = o.tolerance_m.value_or(5.0);
    evaluation.er_distance_m = evaluation.pr_distance_m = tolerance_m;
    // Without laps a place counts as revisited when the truth path has gone at least four
    // tolerances away since, and a loop closure needs 10 s between.
    evaluation.revisit_gap_s = 0;
    evaluation.revisit_gap_path_m = 4 * tolerance_m;
    evaluation.loop_gap_s = 10;
  }
  return evaluation;
}

// The ground truth at frame n: the given trajectory's, else a ratsim export's vehicle pose, else
// the dataset folder's own.
std::optional<PlanarTruth> TruthAt(const std::vector<PoseStamped>& truth, const ImageSequence& seq,
                                   double timestamp_s, int64_t n) {
  // A frame further than this from every ground-truth sample has no ground truth (GPS-like
  // truth at 1 Hz still interpolates).
  constexpr double kMaxTruthGapS = 1.0;
  std::optional<PlanarTruth> gt;
  if (!truth.empty()) {
    if (auto p = InterpolatePose(truth, timestamp_s, kMaxTruthGapS)) {
      gt = PlanarTruth{p->x, p->y, p->Yaw()};
    }
  } else if (!seq.export_truth().empty()) {
    // A ratsim export: the vehicle's exact pose, as the live run scored it.
    const PlanarPose& p = seq.export_truth()[static_cast<size_t>(n)];
    gt = PlanarTruth{p.x_m, p.y_m, p.yaw_rad};
  } else if (!seq.frame_truth().empty()) {
    // A dataset folder's own ground truth, associated with each image by nearest timestamp.
    if (const auto& p = seq.frame_truth()[n]) gt = PlanarTruth{p->x, p->y, p->Yaw()};
  }
  return gt;
}

// A ratsim export's lost frames (timeline.csv) among the frames replayed, when the export's
// vehicle poses are the truth scored (not --groundtruth): so its coverage is the live run's.
// Any other input has no lost-frame truth: none.
std::vector<scenarios::LostFrame> LostFramesReplayed(const ImageSequence& seq, const std::vector<PoseStamped>& truth,
                                                     int64_t frames) {
  std::vector<scenarios::LostFrame> out;
  if (!truth.empty() || seq.export_truth().empty()) return out;
  const bool whole = frames == seq.size();  // else only the lost frames before the last one replayed
  for (const auto& l : seq.export_lost()) {
    if (whole || l.delivered_before < frames) out.push_back(l);
  }
  return out;
}

struct LoopResult {
  int64_t frames = 0;
  bool interrupted = false;
  double elapsed_s = 0;
};

// Every frame (up to --max-frames) through the pipeline into the recorder.
LoopResult ProcessFrames(const ReplayOptions& o, ImageSequence& seq,
                         const std::vector<OdometryRow>& odometry, const std::vector<PoseStamped>& truth,
                         ratslam::Pipeline& pipeline, RunRecorder& recorder) {
  // A ratsim export's laps (timeline.csv) are the passes, as in the live run.
  const std::vector<int>& passes = seq.passes();
  const int64_t total = o.max_frames >= 0 && (seq.size() < 0 || o.max_frames < seq.size())
                            ? o.max_frames : seq.size();
  Progress progress("replay", total, o.quiet);
  const auto start = std::chrono::steady_clock::now();
  cv::Mat image;
  double t = 0;
  std::string name;
  LoopResult loop;
  int64_t& n = loop.frames;
  const std::string odometry_source = OdometrySource(o);
  while ((o.max_frames < 0 || n < o.max_frames) && seq.Next(&image, &t, &name)) {
    if (o.stop && o.stop->load()) {
      loop.interrupted = true;
      break;
    }
    recorder.MarkArrived();  // the profile's source part: reading the frame
    ratslam::FrameInput in;
    in.image = image;
    in.timestamp_s = t;
    in.measure_stage_cpu = o.profile;
    if (!odometry_source.empty()) {
      if (n >= static_cast<int64_t>(odometry.size())) {
        throw InputError(fmt::format("{}: fewer rows than frames", odometry_source));
      }
      in.timestamp_s = odometry[n].timestamp_s;
      in.odometry = odometry[n].odometry;
      in.measure_visual_odometry = true;  // frames.csv reports vo
    }
    ratslam::FrameResult r;
    try {
      r = pipeline.Process(in);
    } catch (const std::invalid_argument& e) {
      throw InputError(name + ": " + e.what());
    }
    const std::optional<PlanarTruth> gt = TruthAt(truth, seq, in.timestamp_s, n);
    recorder.Add(r, name, gt, {}, passes.empty() ? -1 : passes[static_cast<size_t>(n)]);
    ++n;
    progress.Update(n);
  }
  progress.Finish();
  loop.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return loop;
}

// The caller's fields of summary.json (RunRecorder adds the counts and the evaluation).
json SummaryFields(const ReplayOptions& o, const ImageSequence& seq,
                   const std::string& evaluation_source, const ratslam::PipelineParams& params,
                   bool interrupted) {
  json s;
  s["input"] = o.input_label.empty() ? o.input.string() : o.input_label;
  if (seq.format() != "images" && seq.format() != "video") {
    s["input_format"] = seq.format();
    if (!o.groundtruth && !seq.export_truth().empty()) {
      s["groundtruth"] = seq.export_truth_file().string() + " (vehicle pose)";
    } else if (!o.groundtruth && !seq.frame_truth().empty()) {
      s["groundtruth"] = seq.truth_file().string();
    }
  }
  if (!evaluation_source.empty()) s["evaluation_rule"] = evaluation_source;
  if (!seq.passes().empty()) s["passes"] = "timeline.csv laps";
  s["command"] = o.command_line;
  s["preset"] = params.preset;
  s["interrupted"] = interrupted;
  return s;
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
  ImageSequence seq = ImageSequence::Open(o.input, o.rate_hz, {o.image_topic, o.odometry_topic, o.groundtruth_topic});
  const std::vector<OdometryRow> odometry = ReadOdometry(o, seq);
  std::vector<PoseStamped> truth;
  if (o.groundtruth) truth = ReadTumTrajectory(*o.groundtruth);
  if (o.tolerance_m && !(*o.tolerance_m > 0)) throw InputError("--tolerance: must be > 0 metres");

  ratslam::PipelineParams params = ResolveParams(o);
  std::optional<ratslam::Pipeline> pipeline;
  MakePipeline(o, &params, &pipeline);
  WriteTextFile(folder / "params.json", ratslam::ToJson(params).dump(2) + "\n");

  // 2. Frame loop, streaming per-frame rows.
  std::string evaluation_source;
  RunRecorder recorder(folder, ChooseEvaluation(o, seq, &evaluation_source));
  if (o.profile) recorder.EnableProfile();
  const LoopResult loop = ProcessFrames(o, seq, odometry, truth, *pipeline, recorder);
  if (loop.frames == 0) throw InputError(o.input.string() + ": no frames");
  recorder.set_lost_frames(LostFramesReplayed(seq, truth, loop.frames));

  // 3. Map, picture, state, summary.
  const json s = SummaryFields(o, seq, evaluation_source, params, loop.interrupted);
  json out = recorder.Finish(*pipeline, s, o.save_state, loop.elapsed_s);
  if (loop.interrupted) out["text"] = "interrupted: " + out["text"].get<std::string>();
  return out;
}

}  // namespace ratsim
