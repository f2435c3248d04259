#include "cli/run.h"

#include <array>
#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "cli/errors.h"
#include "cli/fusion_recorder.h"
#include "cli/progress.h"
#include "cli/run_recorder.h"
#include "ratslam/io/params_json.h"
#include "ratsim/scenarios/scenario_source.h"
#include "ratsim/sim/frame_log.h"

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

// One stream fed into the pipeline: the scenario itself, or the one it runs `after`; simulated
// live, or read from a recording.
struct Phase {
  scenarios::Scenario scenario;
  bool scored = true;
  std::filesystem::path log;  // "": simulate
};

// A recording's frames as a source, its errors as bad input.
class LogSource : public sim::FrameSource {
 public:
  explicit LogSource(const std::filesystem::path& log) {
    try {
      reader_ = std::make_unique<sim::FrameLogReader>(log);
    } catch (const sim::SimError& e) {
      throw InputError(e.what());
    }
  }
  const sim::StreamInfo& info() const override { return reader_->info(); }
  std::optional<sim::SensorFrame> Next() override {
    try {
      return reader_->Next();
    } catch (const sim::SimError& e) {
      throw InputError(e.what());
    }
  }

 private:
  std::unique_ptr<sim::FrameLogReader> reader_;
};

scenarios::Scenario LoadRecorded(const std::filesystem::path& yaml) {
  if (!std::filesystem::exists(yaml)) {
    throw InputError(yaml.parent_path().string() + ": not a recording folder (no " + yaml.filename().string() + ")");
  }
  return AsInput([&] { return scenarios::LoadScenario(yaml); });
}

size_t CameraIndex(const scenarios::Scenario& s, const std::string& name) {
  if (name.empty()) return 0;
  for (size_t i = 0; i < s.simulation.cameras.size(); ++i) {
    if (s.simulation.cameras[i].name == name) return i;
  }
  throw InputError("scenario " + s.name + " has no camera '" + name + "'");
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
    CameraIndex(s, o.camera);
    s.slam.camera = o.camera;
  }
  if (o.wheel_odometry) {
    if (!s.simulation.odometry) throw InputError("--wheel-odometry: the scenario has no odometry sensor");
    s.slam.odometry = "wheel";
  }
  try {
    for (const auto& a : o.overrides) ratslam::ApplyOverride(a, &s.slam.params);
    ratslam::Validate(s.slam.params);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("--set: ") + e.what());
  }
  return s;
}

namespace {
std::string Share(const json& v) { return v.is_number() ? fmt::format("{:.3f}", v.get<double>()) : "-"; }
}  // namespace

json RunLive(const RunOptions& o, const RunFolder& folder) {
  const scenarios::Scenario s = ResolveScenario(o);
  std::vector<Phase> phases;
  if (!o.replay.empty()) {
    if (std::filesystem::exists(o.replay / "after.rlog")) {
      phases.push_back({LoadRecorded(o.replay / "after.yaml"), false, o.replay / "after.rlog"});
    }
    phases.push_back({s, true, o.replay / "frames.rlog"});
  } else if (!s.after.empty()) {
    scenarios::Scenario prior = AsInput([&] { return scenarios::LoadScenario(s.after); });
    if (!prior.after.empty()) {
      throw InputError(s.after.string() + ": after: a scenario run first cannot itself have 'after'");
    }
    phases.push_back({prior, false, {}});
    phases.push_back({s, true, {}});
  } else {
    phases.push_back({s, true, {}});
  }
  WriteTextFile(folder / "scenario.yaml", scenarios::EffectiveYaml(s));

  ratslam::Pipeline pipeline(s.slam.params);
  WriteTextFile(folder / "params.json", ratslam::ToJson(s.slam.params).dump(2) + "\n");
  RunRecorder recorder(folder, s.evaluation, {"phase", "lap", "camera_fault", "lights_on", "events"});
  if (o.profile) recorder.EnableProfile();

  const bool wheel = s.slam.odometry == "wheel";
  // Fusion (docs/fusion.md): every sensor's reading goes in, and its outputs to fusion.csv.
  const bool fusion = s.slam.params.fusion.enabled;
  std::optional<FusionRecorder> fusion_recorder;
  if (fusion) fusion_recorder.emplace(folder, s.slam.params.fusion, s.evaluation.er_distance_m);
  const auto start = std::chrono::steady_clock::now();
  int64_t simulated = 0, dropped = 0;
  bool interrupted = false;
  long pass_offset = 0;
  double simulated_s = 0;
  json phase_info = json::array();
  for (size_t p = 0; p < phases.size() && !interrupted; ++p) {
    const scenarios::Scenario& ps = phases[p].scenario;
    const size_t cam = CameraIndex(ps, s.slam.camera.empty() ? "" : s.slam.camera);
    std::unique_ptr<sim::FrameSource> source_ptr;
    int64_t expected = 0;
    if (phases[p].log.empty()) {
      auto live = AsInput([&] {
        return std::make_unique<scenarios::SimulatedSource>(ps, folder / "world" / ps.name);
      });
      expected = live->expected_frames();
      source_ptr = std::move(live);
    } else {
      source_ptr = std::make_unique<LogSource>(phases[p].log);
    }
    sim::FrameSource& source = *source_ptr;
    double first_s = -1, last_s = 0;
    Progress progress(fmt::format("run {}{}", ps.name, phases[p].scored ? "" : " (learning first)"),
                      o.max_frames >= 0 ? std::min<int64_t>(o.max_frames, expected) : expected, o.quiet);
    ratslam::Odometry pending;  // odometry of frames that never arrived, carried to the next one
    long max_lap = 0;
    int64_t phase_frames = 0;
    while (o.max_frames < 0 || simulated < o.max_frames) {
      if (o.stop && o.stop->load()) {
        interrupted = true;
        break;
      }
      std::optional<sim::SensorFrame> next = source.Next();
      if (!next) break;
      const sim::SensorFrame& f = *next;
      if (first_s < 0) first_s = f.time_s;
      last_s = f.time_s;
      ++simulated;
      ++phase_frames;
      progress.Update(phase_frames);
      max_lap = std::max(max_lap, f.lap);
      if (f.odometry) {
        pending.translation_m += f.odometry->translation_m;
        pending.rotation_rad += f.odometry->rotation_rad;
      }
      const sim::CameraSample& c = f.cameras.at(cam);
      // With fusion and wheel odometry the other sensors carry a frame the camera missed.
      if ((c.fault == sim::FrameFault::kDropped || c.bgr.empty()) && !(fusion && wheel)) {
        ++dropped;
        continue;
      }
      ratslam::FrameInput in;
      in.timestamp_s = f.time_s;
      in.image = c.bgr;
      if (wheel) in.odometry = pending;
      pending = {};
      if (fusion) in.sensors = FusionReadings(f, source.info(), s.slam.params.fusion, cam);
      const ratslam::FrameResult r = pipeline.Process(in);
      if (fusion_recorder) {
        fusion_recorder->Add(r, f.lap, f.lights_on, phases[p].scored,
                             std::array<double, 2>{f.vehicle.x_m, f.vehicle.y_m});
      }
      std::string events;
      for (const auto& e : f.active_events) events += (events.empty() ? "" : ";") + e;
      recorder.set_scored(phases[p].scored);
      recorder.Add(r, fmt::format("{}#{}", c.name, f.index),
                   PlanarTruth{f.vehicle.x_m, f.vehicle.y_m, f.vehicle.yaw_rad},
                   {ps.name, std::to_string(f.lap), sim::FrameFaultName(c.fault), f.lights_on ? "1" : "0",
                    events},
                   static_cast<int>(pass_offset + f.lap));
    }
    progress.Finish();
    phase_info.push_back({{"scenario", ps.name}, {"scored", phases[p].scored}, {"frames", phase_frames},
                          {"frames_s", last_s - std::max(0.0, first_s)}, {"laps_started", max_lap + 1}});
    simulated_s += last_s - std::max(0.0, first_s);
    pass_offset += max_lap + 1;
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (recorder.frames() == 0) throw std::runtime_error("no camera frame arrived");

  json summary;
  summary["scenario"] = s.name;
  summary["scenario_file"] = s.source.string();
  summary["source"] = o.replay.empty() ? "simulation" : "recording " + o.replay.string();
  summary["world"] = s.world;
  summary["world_variant"] = s.world_variant;
  summary["world_seed"] = s.world_seed;
  summary["random_seed"] = s.random_seed;
  summary["camera"] = s.simulation.cameras[CameraIndex(s, s.slam.camera)].name;
  summary["odometry"] = wheel ? "simulator" : "visual";
  summary["command"] = o.command_line;
  summary["preset"] = s.slam.params.preset;
  summary["phases"] = phase_info;
  summary["frames_simulated"] = simulated;
  summary["frames_dropped"] = dropped;
  summary["simulated_s"] = simulated_s;
  summary["interrupted"] = interrupted;
  json fusion_summary;
  if (fusion_recorder) summary["fusion"] = fusion_summary = fusion_recorder->Finish(pipeline.experience_map().links());
  json out = recorder.Finish(pipeline, summary, /*save_state=*/true, elapsed);
  if (fusion_recorder) {
    std::string w;
    for (const auto& [name, v] : fusion_summary["dark"]["mean_weight"].items()) {
      w += fmt::format(" {} {}", name, v.is_number() ? fmt::format("{:.2f}", v.get<double>()) : "-");
    }
    const json& d = fusion_summary["dark"];
    out["text"] = out["text"].get<std::string>() +
                  fmt::format("fusion: {} dark frames, recall of lit super templates {} (within {:g} m; any {}); "
                              "on lit-frame experiences {}; lit-dark map links {} ({} within {:g} m); "
                              "mean weight in the dark:{} (fusion.csv, fusion.json)\n",
                              d["frames"].get<int64_t>(), Share(d["recall"]), s.evaluation.er_distance_m,
                              Share(d["recall_any"]), Share(d["on_lit_experience"]),
                              fusion_summary["cross_lighting"]["links"].get<int64_t>(),
                              fusion_summary["cross_lighting"]["links_correct"].get<int64_t>(),
                              s.evaluation.er_distance_m, w);
  }

  // The scenario's pass bounds against the metrics just written.
  if (!s.bounds.empty()) {
    json metrics = recorder.metrics();
    if (fusion_recorder) metrics["fusion"] = fusion_summary;  // bounds on fusion.dark.recall etc.
    const auto checks = scenarios::CheckBounds(s.bounds, metrics);
    json list = json::array();
    bool all = true;
    std::string text;
    for (const auto& c : checks) {
      all = all && c.pass;
      json b = {{"metric", c.bound.metric}, {"pass", c.pass}};
      b["value"] = std::isnan(c.value) ? json(nullptr) : json(c.value);
      if (c.bound.min > -1e300) b["min"] = c.bound.min;
      if (c.bound.max < 1e300) b["max"] = c.bound.max;
      list.push_back(b);
      text += fmt::format("  {} {} = {:.4g}{}{}\n", c.pass ? "pass" : "FAIL", c.bound.metric, c.value,
                          c.bound.min > -1e300 ? fmt::format("  (min {:g})", c.bound.min) : "",
                          c.bound.max < 1e300 ? fmt::format("  (max {:g})", c.bound.max) : "");
    }
    WriteTextFile(folder / "bounds.json", json({{"pass", all}, {"bounds", list}}).dump(2) + "\n");
    out["bounds_pass"] = all;
    out["text"] = out["text"].get<std::string>() +
                  fmt::format("bounds of {}: {}\n{}", s.name, all ? "all pass" : "FAILED", text);
  } else {
    out["bounds_pass"] = true;
  }
  if (interrupted) out["text"] = "interrupted: " + out["text"].get<std::string>();
  return out;
}

}  // namespace ratsim
