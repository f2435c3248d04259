#include "cli/run.h"

#include <array>
#include <chrono>
#include <cmath>
#include <memory>

#include <fmt/format.h>

#include "common/errors.h"
#include "cli/fusion_recorder.h"
#include "cli/mcap_recorder.h"
#include "cli/place_recorder.h"
#include "common/progress.h"
#include "cli/run_recorder.h"
#include "ratslam/io/params_json.h"
#include "report/report.h"
#include "ratsim/scenarios/ratslam_system.h"
#include "ratsim/scenarios/seqslam_system.h"

namespace ratsim {
namespace {

using nlohmann::json;

template <class F>
auto AsInput(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const scenarios::ScenarioError& e) {
    throw InputError(e.what());
  }
}

scenarios::Scenario LoadRecorded(const std::filesystem::path& yaml) {
  return AsInput([&] { return scenarios::LoadRecordedScenario(yaml); });
}

size_t CameraIndexOrInputError(const scenarios::Scenario& s, const std::string& name) {
  return AsInput([&] { return scenarios::CameraIndex(s, name); });
}

std::string Share(const json& v) { return v.is_number() ? fmt::format("{:.3f}", v.get<double>()) : "-"; }

// A progress bar per phase.
class ProgressObserver : public scenarios::RunObserver {
 public:
  ProgressObserver(long long max_frames, bool quiet) : max_frames_(max_frames), quiet_(quiet) {}
  void PhaseStarted(const scenarios::Phase& phase, std::int64_t expected) override {
    progress_.emplace(fmt::format("run {}{}", phase.scenario.name, phase.scored ? "" : " (learning first)"),
                      max_frames_ >= 0 ? std::min<int64_t>(max_frames_, expected) : expected, quiet_);
    frames_ = 0;
  }
  void FrameArrived(const scenarios::Phase&, const sim::SensorFrame&) override { progress_->Update(++frames_); }
  void PhaseEnded(const scenarios::PhaseSummary&) override { progress_->Finish(); }

 private:
  long long max_frames_;
  bool quiet_;
  std::optional<Progress> progress_;
  std::int64_t frames_ = 0;
};

// frames.csv's run columns: phase, lap, camera fault, lights, events.
std::vector<std::string> RunColumns(const scenarios::FrameContext& c) {
  const sim::CameraSample& cam = c.frame.cameras.at(c.observation.camera);
  std::string events;
  for (const auto& e : c.frame.active_events) events += (events.empty() ? "" : ";") + e;
  return {c.phase.scenario.name, std::to_string(c.frame.lap), sim::FrameFaultName(cam.fault),
          c.frame.lights_on ? "1" : "0", events};
}
const std::vector<std::string> kRunColumns = {"phase", "lap", "camera_fault", "lights_on", "events"};

std::string FrameName(const scenarios::FrameContext& c) {
  return fmt::format("{}#{}", c.frame.cameras.at(c.observation.camera).name, c.frame.index);
}

// Every decided frame's thumbnail, samples/<frame>.jpg: the report embeds a few and removes the
// rest (a live run has no image files of its own to show). Disk, not memory: a long run stays flat.
void SaveSample(const RunFolder& folder, int64_t frame, const scenarios::FrameContext& c) {
  const std::string jpg = ThumbnailJpeg(c.frame.cameras.at(c.observation.camera).bgr);
  if (jpg.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(folder / "samples", ec);
  WriteTextFile(folder / "samples" / (std::to_string(frame) + ".jpg"), jpg);  // bytes as given
}

// RatSLAM's own files: frames.csv with the pipeline's columns, the experience map, map_state.bin,
// and with fusion fusion.csv / fusion.json (whose summary bounds may check as fusion.*).
class RatSlamObserver : public scenarios::RunObserver {
 public:
  RatSlamObserver(const RunFolder& folder, const scenarios::Scenario& s, const scenarios::RatSlamSystem& system,
                  bool profile)
      : folder_(folder), system_(system), recorder_(folder, s.evaluation, kRunColumns) {
    if (profile) recorder_.EnableProfile();
    // The runner keeps every frame's record and decision (RunResult) until the run ends.
    recorder_.set_runner_bytes_per_frame(sizeof(scenarios::FrameRecord) + sizeof(scenarios::PlaceDecision));
    recorder_.use_runner_records();  // one record a frame: the runner's, scored by the runner
    if (s.slam.params.fusion.enabled) fusion_.emplace(folder, s.slam.params.fusion);
  }
  // The profile's split of a frame's CPU time: simulated until here, SLAM's from here.
  void FrameArrived(const scenarios::Phase&, const sim::SensorFrame&) override { recorder_.MarkArrived(); }
  void FrameDecided(const scenarios::FrameContext& c) override {
    const ratslam::FrameResult& r = system_.last_result();
    const sim::TruthState& v = c.frame.vehicle;
    if (fusion_) fusion_->Add(r, c.frame.lap, c.frame.lights_on);
    recorder_.set_scored(c.phase.scored);
    recorder_.Add(r, FrameName(c), PlanarTruth{v.x_m, v.y_m, v.yaw_rad()}, RunColumns(c), c.record.pass);
    SaveSample(folder_, r.frame, c);
    recorder_.MarkRecorded();
  }
  // fusion.csv closed and the runner's fusion measures written as fusion.json.
  void AddMetrics(const scenarios::RunResult& r, json*) override {
    if (fusion_) fusion_->Finish(r.metrics.fusion.value());
  }
  RunRecorder& recorder() { return recorder_; }

 private:
  const RunFolder& folder_;
  const scenarios::RatSlamSystem& system_;
  RunRecorder recorder_;
  std::optional<FusionRecorder> fusion_;
};

// Any other system: its decisions and pose estimates (place_recorder.h).
class PlaceObserver : public scenarios::RunObserver {
 public:
  PlaceObserver(const RunFolder& folder, const scenarios::Scenario& s)
      : folder_(folder), recorder_(folder, s.evaluation, kRunColumns) {}
  void FrameDecided(const scenarios::FrameContext& c) override {
    recorder_.Add(c.record, c.decision, FrameName(c), RunColumns(c));
    SaveSample(folder_, c.record.frame, c);
  }
  PlaceRecorder& recorder() { return recorder_; }

 private:
  const RunFolder& folder_;
  PlaceRecorder recorder_;
};

bool IsSeqSlamOverride(const std::string& assignment) { return assignment.rfind("seqslam.", 0) == 0; }

// The built-in system, with its --set seqslam.* overrides; seqslam.json records its parameters.
std::unique_ptr<scenarios::SystemUnderTest> BuiltInSystem(const RunOptions& o, const scenarios::Scenario& s,
                                                          const RunFolder& folder) {
  if (o.system == "ratslam") {
    for (const auto& a : o.overrides) {
      if (IsSeqSlamOverride(a)) throw InputError("--set " + a + ": only with --system seqslam");
    }
    return std::make_unique<scenarios::RatSlamSystem>(s.slam);
  }
  if (o.system == "seqslam") {
    ratslam::SeqSlamParams p;
    try {
      for (const auto& a : o.overrides) {
        if (IsSeqSlamOverride(a)) ratslam::ApplyOverride(a, &p);
      }
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
    WriteTextFile(folder / "seqslam.json", ratslam::ToJson(p).dump(2) + "\n");
    return std::make_unique<scenarios::SeqSlamSystem>(p);
  }
  throw InputError("--system: '" + o.system + "' is not a built-in system (ratslam, seqslam)");
}

json RunSummary(const RunOptions& o, const scenarios::Scenario& s, const scenarios::RunResult& r) {
  json summary;
  summary["scenario"] = s.name;
  summary["scenario_file"] = s.source.string();
  summary["source"] = o.replay.empty() ? "simulation" : "recording " + o.replay.string();
  summary["world"] = s.world;
  summary["world_variant"] = s.world_variant;
  summary["world_seed"] = s.world_seed;
  summary["random_seed"] = s.random_seed;
  summary["camera"] = s.simulation.cameras[CameraIndexOrInputError(s, s.slam.camera)].name;
  summary["odometry"] = s.slam.odometry == "wheel" ? "simulator" : "visual";
  summary["command"] = o.command_line;
  if (r.system != "ratslam") summary["system"] = r.system;
  summary["preset"] = s.slam.params.preset;
  json phases = json::array();
  for (const auto& p : r.phases) {
    phases.push_back({{"scenario", p.scenario}, {"scored", p.scored}, {"frames", p.frames},
                      {"frames_s", p.frames_s}, {"laps_started", p.laps_started}});
  }
  summary["phases"] = phases;
  summary["frames_simulated"] = r.frames_simulated;
  summary["frames_dropped"] = r.frames_dropped;
  summary["simulated_s"] = r.simulated_s;
  summary["interrupted"] = r.interrupted;
  if (r.metrics.fusion) summary["fusion"] = scenarios::ToJson(*r.metrics.fusion);
  return summary;
}

std::string FusionText(const json& fusion, double tolerance_m) {
  std::string w;
  for (const auto& [name, v] : fusion["dark"]["mean_weight"].items()) {
    w += fmt::format(" {} {}", name, v.is_number() ? fmt::format("{:.2f}", v.get<double>()) : "-");
  }
  const json& d = fusion["dark"];
  return fmt::format("fusion: {} dark frames, recall of lit super templates {} (within {:g} m; any {}); "
                     "on lit-frame experiences {}; lit-dark map links {} ({} within {:g} m); "
                     "mean weight in the dark:{} (fusion.csv, fusion.json)\n",
                     d["frames"].get<int64_t>(), Share(d["recall"]), tolerance_m, Share(d["recall_any"]),
                     Share(d["on_lit_experience"]), fusion["cross_lighting"]["links"].get<int64_t>(),
                     fusion["cross_lighting"]["links_correct"].get<int64_t>(), tolerance_m, w);
}

// bounds.json and the bounds' lines of the summary text.
std::string XmlEscape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string BoundLimits(const scenarios::Bound& b) {
  return fmt::format("{}{}", b.min > -1e300 ? fmt::format("  (min {:g})", b.min) : "",
                     b.max < 1e300 ? fmt::format("  (max {:g})", b.max) : "");
}

// bounds.xml: JUnit's format, one test case per bound, so a CI system lists which bound failed.
std::string BoundsJunit(const scenarios::Scenario& s, const scenarios::RunResult& r) {
  int failures = 0;
  std::string cases;
  for (const auto& c : r.bounds) {
    cases += fmt::format("    <testcase classname=\"ratsim.bounds.{}\" name=\"{}\"", XmlEscape(s.name),
                         XmlEscape(c.bound.metric));
    if (c.pass) {
      cases += "/>\n";
      continue;
    }
    ++failures;
    cases += fmt::format(">\n      <failure message=\"{} = {:.6g}{}\"/>\n    </testcase>\n", XmlEscape(c.bound.metric),
                         c.value, XmlEscape(BoundLimits(c.bound)));
  }
  const std::string counts = fmt::format("tests=\"{}\" failures=\"{}\"", r.bounds.size(), failures);
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"ratsim\" " + counts +
         ">\n  <testsuite name=\"" + XmlEscape(s.name) + "\" " + counts + ">\n" + cases + "  </testsuite>\n</testsuites>\n";
}

// bounds.json and bounds.xml; returns the text, failing bounds first.
std::string WriteBounds(const RunFolder& folder, const scenarios::Scenario& s, const scenarios::RunResult& r) {
  json list = json::array();
  std::string failed, passed;
  for (const auto& c : r.bounds) {
    json b = {{"metric", c.bound.metric}, {"pass", c.pass}};
    b["value"] = std::isnan(c.value) ? json(nullptr) : json(c.value);
    if (c.bound.min > -1e300) b["min"] = c.bound.min;
    if (c.bound.max < 1e300) b["max"] = c.bound.max;
    list.push_back(b);
    (c.pass ? passed : failed) +=
        fmt::format("  {} {} = {:.4g}{}\n", c.pass ? "pass" : "FAIL", c.bound.metric, c.value, BoundLimits(c.bound));
  }
  WriteTextFile(folder / "bounds.json", json({{"pass", r.bounds_pass}, {"bounds", list}}).dump(2) + "\n");
  WriteTextFile(folder / "bounds.xml", BoundsJunit(s, r));
  return fmt::format("bounds of {}: {}\n{}{}", s.name, r.bounds_pass ? "all pass" : "FAILED", failed, passed);
}

}  // namespace

scenarios::Scenario ResolveScenario(const RunOptions& o) {
  scenarios::Scenario s;
  if (!o.replay.empty()) {
    if (!o.scenario.empty() || !o.world.empty()) throw InputError("--replay: give no scenario file or --world");
    if (o.seed || o.duration_s) throw InputError("--replay: a recording's frames are fixed (no --seed or --duration)");
    s = LoadRecorded(o.replay / "scenario.yaml");
  } else if (!o.scenario.empty()) {
    if (!o.world.empty()) throw InputError("give a scenario file or --world, not both");
    s = AsInput([&] { return scenarios::LoadScenario(o.scenario); });
  } else if (!o.world.empty()) {
    s = AsInput([&] { return scenarios::WorldScenario(o.world); });
  } else {
    s = scenarios::DefaultScenario();
  }
  if (o.seed) s.random_seed = *o.seed;
  if (o.duration_s) {
    if (!(*o.duration_s > 0) || !std::isfinite(*o.duration_s)) {
      throw InputError("--duration: must be a positive number of seconds");
    }
    s.duration_s = *o.duration_s;
    s.laps = 0;
  }
  if (!o.camera.empty()) {
    CameraIndexOrInputError(s, o.camera);
    s.slam.camera = o.camera;
  }
  if (o.wheel_odometry) {
    if (!s.simulation.odometry) throw InputError("--wheel-odometry: the scenario has no odometry sensor");
    s.slam.odometry = "wheel";
  }
  try {
    for (const auto& a : o.overrides) {
      if (!IsSeqSlamOverride(a)) ratslam::ApplyOverride(a, &s.slam.params);
    }
    ratslam::Validate(s.slam.params);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("--set: ") + e.what());
  }
  return s;
}

json RunLive(const RunOptions& o, const RunFolder& folder, scenarios::SystemUnderTest* external,
             scenarios::RunResult* result_out) {
  const scenarios::Scenario s = ResolveScenario(o);
  std::unique_ptr<scenarios::SystemUnderTest> built_in;
  if (!external) built_in = BuiltInSystem(o, s, folder);
  scenarios::SystemUnderTest& system = external ? *external : *built_in;
  WriteTextFile(folder / "scenario.yaml", scenarios::EffectiveYaml(s));
  WriteTextFile(folder / "params.json", ratslam::ToJson(s.slam.params).dump(2) + "\n");

  auto* ratslam_system = dynamic_cast<scenarios::RatSlamSystem*>(&system);
  std::optional<RatSlamObserver> ratslam_observer;
  std::optional<PlaceObserver> place_observer;
  ProgressObserver progress(o.max_frames, o.quiet);
  std::vector<scenarios::RunObserver*> observers = {&progress};
  if (ratslam_system) {
    ratslam_system->set_measure_stage_cpu(o.profile);
    observers.push_back(&ratslam_observer.emplace(folder, s, *ratslam_system, o.profile));
  } else {
    observers.push_back(&place_observer.emplace(folder, s));
  }
  std::optional<McapRecorder> mcap;
  if (o.mcap) observers.push_back(&mcap.emplace(folder / "run.mcap", s, ratslam_system));
  scenarios::RunnerOptions options;
  options.recording = o.replay;
  options.asset_dir = folder / "world";
  options.max_frames = o.max_frames;
  options.stop = o.stop;
  options.prefetch_frames = o.prefetch_frames;
  const auto start = std::chrono::steady_clock::now();
  scenarios::RunResult r = AsInput([&] { return scenarios::RunScenario(s, system, options, observers); });
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const json summary = RunSummary(o, s, r);
  json out = ratslam_system ? ratslam_observer->recorder().Finish(ratslam_system->pipeline(), summary, true, elapsed, &r)
                            : place_observer->recorder().Finish(r, summary, elapsed);
  if (r.metrics.fusion) {
    out["text"] = out["text"].get<std::string>() + FusionText(scenarios::ToJson(*r.metrics.fusion), s.evaluation.er_distance_m);
  }
  if (mcap) out["text"] = out["text"].get<std::string>() + mcap->Summary();
  out["bounds_pass"] = r.bounds_pass;
  if (!s.bounds.empty()) {
    // A failing bound is the first thing the reader sees; passing ones follow the summary.
    const std::string bounds = WriteBounds(folder, s, r);
    out["text"] = r.bounds_pass ? out["text"].get<std::string>() + bounds : bounds + out["text"].get<std::string>();
  }
  if (r.interrupted) out["text"] = "interrupted: " + out["text"].get<std::string>();
  if (result_out) *result_out = std::move(r);
  return out;
}

}  // namespace ratsim
