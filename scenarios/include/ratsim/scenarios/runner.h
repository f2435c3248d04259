// The scenario loop as a library: a scenario (and the one it runs `after`, learnt first and not
// scored), simulated live or read from a recording, fed frame by frame to a system under test
// (system.h), every decision scored against the ground truth by one scorer (evaluation.h) and the
// scenario's bounds checked. Files are not its business: a RunObserver (the CLI's recorders)
// sees every frame and writes what it wants.
//
//   Scenario s = LoadScenario("scenarios/ci/lab_lights_out_short.yaml");
//   RatSlamSystem slam(s);
//   RunResult r = RunScenario(s, slam, {});
//   r.metrics.evaluation->precision_recall.counts.precision();
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ratsim/scenarios/evaluation.h"
#include "ratsim/scenarios/fusion_score.h"
#include "ratsim/scenarios/scenario.h"
#include "ratsim/scenarios/system.h"
#include "ratsim/sim/frame_source.h"

namespace ratsim::scenarios {

// One stream fed to the system: the scenario itself or the one it runs `after`.
struct Phase {
  Scenario scenario;
  bool scored = true;
  std::filesystem::path log;  // a recording's frames.rlog / after.rlog; "": simulate
};

// A recording folder's scenario file (scenario.yaml or after.yaml). Throws ScenarioError "DIR: not
// a recording folder (no FILE)" when it is missing.
Scenario LoadRecordedScenario(const std::filesystem::path& yaml);
// The index of the scenario's camera `name` ("": the first). Throws ScenarioError naming it.
size_t CameraIndex(const Scenario& scenario, const std::string& name);

// The phases of a run: `after` first (unscored), then the scenario. From a recording folder
// (`ratsim record`): its after.rlog/after.yaml, then frames.rlog. Throws ScenarioError.
std::vector<Phase> PlanPhases(const Scenario& scenario, const std::filesystem::path& recording = {});

struct RunnerOptions {
  std::filesystem::path recording;  // a recording folder instead of simulating
  std::filesystem::path asset_dir;  // where live worlds are generated ("": a temporary folder)
  std::int64_t max_frames = -1;     // stop after this many frames of the stream (-1: all)
  const std::atomic<bool>* stop = nullptr;  // set: end after the current frame
  // Set: each phase's frames come from here instead of the simulator or the recording (a user's
  // own stream, hand-made frames in tests).
  std::function<std::unique_ptr<sim::FrameSource>(const Phase&)> source;
  // Frames the simulator or the recording makes ahead on a thread of their own while the system
  // processes the current one (sim::PrefetchSource; the same frames). 0: made on the caller's
  // thread when asked. `source` above is never read ahead. A simulation read ahead renders with
  // one thread (render.threads 1), so GL is only ever used by the thread that reads ahead.
  int prefetch_frames = 0;
};

struct PhaseSummary {
  std::string scenario;
  bool scored = true;
  std::int64_t frames = 0;  // of the stream
  double frames_s = 0;      // first to last frame time
  long laps_started = 0;
};

// Frames the system could have been scored on, and what became of them. The shares are of
// `frames` (NaN without frames), so a system that misses frames cannot look better than one that
// does not.
struct Coverage {
  std::int64_t frames = 0;     // scored frames of the stream
  std::int64_t dropped = 0;    // not taken (the camera frame was lost)
  std::int64_t undecided = 0;  // taken, but no decision
  std::int64_t decided = 0;    // taken with a decision
  std::int64_t with_truth = 0; // decided frames that had ground truth
  double decided_share() const;
};

struct Metrics {
  // nullopt without ground truth; its coverage (lost frames scored) is always set.
  std::optional<EvaluationResult> evaluation;
  Coverage coverage;
  std::optional<FusionMetrics> fusion;  // RatSLAM with fusion (fusion_score.h)
  // Metrics observers added (RunObserver::AddMetrics), for bounds.
  nlohmann::json extra = nlohmann::json::object();
  // metrics.json's tree: the evaluation; with_extra adds "fusion" and the observers' fields,
  // which is what bound paths name.
  nlohmann::json ToJson(bool with_extra) const;
};

struct RunResult {
  std::string system;
  std::vector<PhaseSummary> phases;
  std::int64_t frames_simulated = 0;  // every phase
  std::int64_t frames_dropped = 0;
  double simulated_s = 0;
  bool interrupted = false;
  std::vector<FrameRecord> records;  // one per frame taken, in order
  std::vector<PlaceDecision> decisions;  // same order
  // Every frame not taken, with its truth, for metrics.json's coverage (EvaluateCoverage).
  std::vector<LostFrame> lost;
  Metrics metrics;
  std::vector<BoundCheck> bounds;  // the scenario's bounds against `metrics` (extra included)
  bool bounds_pass = true;
};

// What an observer sees of each frame.
struct FrameContext {
  const Phase& phase;
  const sim::SensorFrame& frame;  // truth included: observers score and record
  const sim::StreamInfo& info;
  const Observation& observation;
  const PlaceDecision& decision;
  const FrameRecord& record;
};

class RunObserver {
 public:
  virtual ~RunObserver() = default;
  // expected_frames: of this phase, for progress (0: unknown).
  virtual void PhaseStarted(const Phase& /*phase*/, std::int64_t /*expected_frames*/) {}
  // The phase's stream is open: its sensors, before its first frame.
  virtual void StreamOpened(const Phase& /*phase*/, const sim::StreamInfo& /*info*/) {}
  // Every frame of the stream, taken or not, before the system sees it.
  virtual void FrameArrived(const Phase& /*phase*/, const sim::SensorFrame& /*frame*/) {}
  // Every frame taken, after the system's decision.
  virtual void FrameDecided(const FrameContext& /*context*/) {}
  virtual void PhaseEnded(const PhaseSummary& /*summary*/) {}
  // After the loop, before the bounds are checked: add metrics (Metrics::extra).
  virtual void AddMetrics(const RunResult& /*result*/, nlohmann::json* /*extra*/) {}
};

// Runs the scenario's phases through `system`. Throws ScenarioError on bad input (a recording
// that does not read, a sensor the scenario lacks), std::runtime_error when no frame was taken.
RunResult RunScenario(const Scenario& scenario, SystemUnderTest& system, const RunnerOptions& options,
                      const std::vector<RunObserver*>& observers = {});

// The runner's scoring alone, on plain per-frame decisions (the Python scorer): records from the
// decisions and truth, numbered as RunScenario numbers them.
std::vector<FrameRecord> ScoreRecords(const std::vector<PlaceDecision>& decisions,
                                      const std::vector<std::optional<TruthPose>>& truth,
                                      const std::vector<double>& timestamps_s,
                                      const std::vector<int>& passes = {});

}  // namespace ratsim::scenarios
