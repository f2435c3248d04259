#include "ratsim/scenarios/runner.h"

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>

#include "ratsim/scenarios/ratslam_system.h"
#include "ratsim/scenarios/scenario_source.h"
#include "ratsim/sim/frame_log.h"
#include "ratsim/sim/prefetch_source.h"

namespace ratsim::scenarios {
namespace {

// A recording's frames as a source, its errors as bad input.
class LogSource : public sim::FrameSource {
 public:
  explicit LogSource(const std::filesystem::path& log) {
    try {
      reader_ = std::make_unique<sim::FrameLogReader>(log);
    } catch (const sim::SimError& e) {
      throw ScenarioError(e.what());
    }
  }
  const sim::StreamInfo& info() const override { return reader_->info(); }
  std::optional<sim::SensorFrame> Next() override {
    try {
      return reader_->Next();
    } catch (const sim::SimError& e) {
      throw ScenarioError(e.what());
    }
  }

 private:
  std::unique_ptr<sim::FrameLogReader> reader_;
};

// The source made by make(), read ahead on a thread of its own (prefetch_frames > 0) or directly.
std::unique_ptr<sim::FrameSource> Prefetched(const std::function<std::unique_ptr<sim::FrameSource>()>& make,
                                             int prefetch_frames) {
  if (prefetch_frames <= 0) return make();
  return std::make_unique<sim::PrefetchSource>(make, prefetch_frames);
}

// A folder for live worlds' assets when the caller gave none, removed with the run.
class TemporaryFolder {
 public:
  TemporaryFolder() {
    static std::atomic<int> counter{0};
    path_ = std::filesystem::temp_directory_path() /
            ("ratsim-world-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::filesystem::create_directories(path_);
  }
  ~TemporaryFolder() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

FrameRecord ToRecord(const PlaceDecision& d, const Observation& o, const sim::SensorFrame& f, int pass,
                     bool scored) {
  FrameRecord r;
  r.frame = o.frame;
  r.timestamp_s = o.time_s;
  r.truth = TruthPose{f.vehicle.x_m, f.vehicle.y_m, f.vehicle.yaw_rad()};
  r.corrupted = d.undecided;
  r.template_id = d.place_id;
  r.learnt = d.new_place;
  r.pass = pass;
  r.scored = scored;
  return r;
}

// The loop over one phase's frames; counters carry across phases.
struct Loop {
  const Scenario& scenario;
  SystemUnderTest& system;
  const RunnerOptions& options;
  const std::vector<RunObserver*>& observers;
  RunResult& result;
  int new_places = 0;  // numbers the new places a system leaves unnumbered
  long pass_offset = 0;

  void RunPhase(const Phase& phase, sim::FrameSource& source) {
    const size_t cam = CameraIndex(phase.scenario, scenario.slam.camera);
    PhaseSummary summary{phase.scenario.name, phase.scored};
    double first_s = -1, last_s = 0;
    std::optional<sim::OdometrySample> pending;  // odometry of frames not taken
    long max_lap = 0;
    while (options.max_frames < 0 || result.frames_simulated < options.max_frames) {
      if (options.stop && options.stop->load()) {
        result.interrupted = true;
        break;
      }
      std::optional<sim::SensorFrame> next = source.Next();
      if (!next) break;
      const sim::SensorFrame& f = *next;
      if (first_s < 0) first_s = f.time_s;
      last_s = f.time_s;
      ++result.frames_simulated;
      ++summary.frames;
      max_lap = std::max(max_lap, f.lap);
      for (RunObserver* o : observers) o->FrameArrived(phase, f);
      if (f.odometry) {
        if (!pending) pending = sim::OdometrySample{};
        pending->translation_m += f.odometry->translation_m;
        pending->rotation_rad += f.odometry->rotation_rad;
      }
      Observation obs = Observe(f, source.info(), cam, pending);
      obs.frame = static_cast<std::int64_t>(result.records.size());
      if (phase.scored) ++result.metrics.coverage.frames;
      if (!system.Takes(obs)) {
        ++result.frames_dropped;
        if (phase.scored) ++result.metrics.coverage.dropped;
        // Live and recorded frames carry truth even when the camera frame was lost.
        result.lost.push_back({static_cast<std::int64_t>(result.records.size()), obs.time_s,
                               TruthPose{f.vehicle.x_m, f.vehicle.y_m, f.vehicle.yaw_rad()},
                               static_cast<int>(pass_offset + f.lap), phase.scored});
        continue;
      }
      pending.reset();
      PlaceDecision d = system.Process(obs);
      if (d.new_place && d.place_id < 0) d.place_id = new_places;
      new_places += d.new_place;
      result.records.push_back(ToRecord(d, obs, f, static_cast<int>(pass_offset + f.lap), phase.scored));
      result.decisions.push_back(d);
      if (phase.scored) {
        Coverage& c = result.metrics.coverage;
        ++(d.undecided ? c.undecided : c.decided);
        c.with_truth += !d.undecided;  // live and recorded frames always carry truth
      }
      const FrameContext context{phase, f, source.info(), obs, result.decisions.back(), result.records.back()};
      for (RunObserver* o : observers) o->FrameDecided(context);
    }
    summary.frames_s = last_s - std::max(0.0, first_s);
    summary.laps_started = max_lap + 1;
    result.simulated_s += summary.frames_s;
    pass_offset += max_lap + 1;
    result.phases.push_back(summary);
    for (RunObserver* o : observers) o->PhaseEnded(summary);
  }
};

// RatSLAM with fusion: the fusion paper's measures, frame by frame.
class FusionObserver : public RunObserver {
 public:
  FusionObserver(const RatSlamSystem& system, double tolerance_m)
      : system_(system), score_(system.pipeline().params().fusion, tolerance_m) {}
  void FrameDecided(const FrameContext& c) override {
    score_.Add(system_.last_result(), c.frame.lights_on, c.phase.scored,
               std::array<double, 2>{c.frame.vehicle.x_m, c.frame.vehicle.y_m});
  }
  FusionMetrics Finish() const { return score_.Finish(system_.pipeline().experience_map().links()); }

 private:
  const RatSlamSystem& system_;
  FusionScore score_;
};

}  // namespace

Scenario LoadRecordedScenario(const std::filesystem::path& yaml) {
  if (!std::filesystem::exists(yaml)) {
    throw ScenarioError(yaml.parent_path().string() + ": not a recording folder (no " + yaml.filename().string() + ")");
  }
  return LoadScenario(yaml);
}

size_t CameraIndex(const Scenario& s, const std::string& name) {
  if (name.empty()) return 0;
  for (size_t i = 0; i < s.simulation.cameras.size(); ++i) {
    if (s.simulation.cameras[i].name == name) return i;
  }
  throw ScenarioError("scenario " + s.name + " has no camera '" + name + "'");
}

double Coverage::decided_share() const {
  return frames > 0 ? double(decided) / double(frames) : std::numeric_limits<double>::quiet_NaN();
}

nlohmann::json Metrics::ToJson(bool with_extra) const {
  nlohmann::json j = evaluation ? scenarios::ToJson(*evaluation) : nlohmann::json();
  if (with_extra) {
    if (fusion) j["fusion"] = scenarios::ToJson(*fusion);
    for (const auto& [key, value] : extra.items()) j[key] = value;
  }
  return j;
}

std::vector<Phase> PlanPhases(const Scenario& s, const std::filesystem::path& recording) {
  std::vector<Phase> phases;
  if (!recording.empty()) {
    if (std::filesystem::exists(recording / "after.rlog")) {
      phases.push_back({LoadRecordedScenario(recording / "after.yaml"), false, recording / "after.rlog"});
    }
    phases.push_back({s, true, recording / "frames.rlog"});
  } else if (!s.after.empty()) {
    Scenario prior = LoadScenario(s.after);
    if (!prior.after.empty()) {
      throw ScenarioError(s.after.string() + ": after: a scenario run first cannot itself have 'after'");
    }
    phases.push_back({prior, false, {}});
    phases.push_back({s, true, {}});
  } else {
    phases.push_back({s, true, {}});
  }
  return phases;
}

RunResult RunScenario(const Scenario& s, SystemUnderTest& system, const RunnerOptions& options,
                      const std::vector<RunObserver*>& observers) {
  const std::vector<Phase> phases = PlanPhases(s, options.recording);
  CameraIndex(s, s.slam.camera);
  std::optional<TemporaryFolder> temporary;  // made when a live phase needs one

  RunResult result;
  result.system = system.name();
  const auto* ratslam_system = dynamic_cast<const RatSlamSystem*>(&system);
  std::optional<FusionObserver> fusion;
  std::vector<RunObserver*> all = observers;
  if (ratslam_system && ratslam_system->pipeline().params().fusion.enabled) {
    all.insert(all.begin(), &fusion.emplace(*ratslam_system, s.evaluation.er_distance_m));
  }
  Loop loop{s, system, options, all, result};
  for (const Phase& phase : phases) {
    if (result.interrupted) break;
    std::unique_ptr<sim::FrameSource> source;
    std::int64_t expected = 0;
    if (options.source) {
      source = options.source(phase);
    } else if (phase.log.empty()) {
      if (options.asset_dir.empty() && !temporary) temporary.emplace();
      const std::filesystem::path assets = temporary ? temporary->path() : options.asset_dir;
      const std::filesystem::path dir = assets / phase.scenario.name;
      // Read ahead, with one GL context (MakeSimulatedSource says why).
      source = MakeSimulatedSource(phase.scenario, dir, options.prefetch_frames, &expected);
    } else {
      const std::filesystem::path log = phase.log;
      source = Prefetched([log] { return std::make_unique<LogSource>(log); }, options.prefetch_frames);
    }
    for (RunObserver* o : all) o->PhaseStarted(phase, expected);
    for (RunObserver* o : all) o->StreamOpened(phase, source->info());
    loop.RunPhase(phase, *source);
  }
  if (result.records.empty()) throw std::runtime_error("no camera frame arrived");

  Metrics& m = result.metrics;
  m.evaluation = Evaluate(result.records, system.Map(), s.evaluation);
  m.evaluation->coverage = EvaluateCoverage(result.records, result.lost, *m.evaluation);
  if (fusion) m.fusion = fusion->Finish();
  for (RunObserver* o : all) o->AddMetrics(result, &m.extra);
  if (!s.bounds.empty()) {
    result.bounds = CheckBounds(s.bounds, m.ToJson(/*with_extra=*/true));
    for (const BoundCheck& c : result.bounds) result.bounds_pass = result.bounds_pass && c.pass;
  }
  return result;
}

std::vector<FrameRecord> ScoreRecords(const std::vector<PlaceDecision>& decisions,
                                      const std::vector<std::optional<TruthPose>>& truth,
                                      const std::vector<double>& timestamps_s, const std::vector<int>& passes) {
  if (truth.size() != decisions.size() || timestamps_s.size() != decisions.size() ||
      (!passes.empty() && passes.size() != decisions.size())) {
    throw std::invalid_argument("ScoreRecords: decisions, truth, timestamps and passes differ in length");
  }
  std::vector<FrameRecord> out;
  out.reserve(decisions.size());
  int new_places = 0;
  for (size_t i = 0; i < decisions.size(); ++i) {
    PlaceDecision d = decisions[i];
    if (d.new_place && d.place_id < 0) d.place_id = new_places;
    new_places += d.new_place;
    FrameRecord r;
    r.frame = static_cast<std::int64_t>(i);
    r.timestamp_s = timestamps_s[i];
    r.truth = truth[i];
    r.corrupted = d.undecided;
    r.template_id = d.place_id;
    r.learnt = d.new_place;
    r.pass = passes.empty() ? -1 : passes[i];
    out.push_back(r);
  }
  return out;
}

}  // namespace ratsim::scenarios
