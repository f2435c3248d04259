// The runner with hand-made frames (RunnerOptions::source) and scripted systems: what a system
// receives, how its decisions are numbered and scored, dropped frames and their odometry,
// coverage, bounds, stopping; and RatSLAM through the runner against the pipeline driven by hand.
#include "ratsim/scenarios/runner.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <map>

#include "ratsim/scenarios/ratslam_system.h"
#include "ratsim/scenarios/seqslam_system.h"

namespace ratsim::scenarios {
namespace {

constexpr int kPlaces = 20;

// Two laps along a 20 m line: place k at x = k m, its image a flat grey of value 10 k + 20
// (plus a small pattern, so RatSLAM's templates differ), 1 m of wheel odometry per frame.
// Frame `drop` (stream index) loses its camera image.
class LineSource : public sim::FrameSource {
 public:
  explicit LineSource(int laps = 2, int drop = -1) : laps_(laps), drop_(drop) {
    sim::CameraInfo c;
    c.name = "camera_front";
    c.width_px = 32;
    c.height_px = 24;
    info_.cameras = {c};
    info_.frame_rate_hz = 10;
  }
  const sim::StreamInfo& info() const override { return info_; }
  std::optional<sim::SensorFrame> Next() override {
    if (i_ >= laps_ * kPlaces) return std::nullopt;
    sim::SensorFrame f;
    f.index = i_;
    f.time_s = 0.1 * double(i_);
    f.lap = i_ / kPlaces;
    const int place = i_ % kPlaces;
    f.vehicle.x_m = place;
    sim::CameraSample c;
    c.name = "camera_front";
    if (i_ == drop_) {
      c.fault = sim::FrameFault::kDropped;
    } else {
      c.bgr = cv::Mat(24, 32, CV_8UC3, cv::Scalar::all(10 * place + 20));
      c.bgr(cv::Rect(place % 8 * 4, 4, 4, 16)).setTo(cv::Scalar::all(255));
    }
    f.cameras = {c};
    f.odometry = sim::OdometrySample{1.0, 0.0};
    f.imu = {sim::ImuSample{f.time_s, {1, 2, 3}, {4, 5, 6}, {7, 7, 7}, {8, 8, 8}}};
    ++i_;
    return f;
  }

 private:
  sim::StreamInfo info_;
  int laps_, drop_;
  int i_ = 0;
};

Scenario LineScenario() {
  Scenario s;
  s.name = "line";
  s.evaluation = IndoorConfig();  // 1 m
  return s;
}

RunnerOptions LineOptions(int laps = 2, int drop = -1) {
  RunnerOptions o;
  o.source = [laps, drop](const Phase&) { return std::make_unique<LineSource>(laps, drop); };
  return o;
}

// Knows each place by its image's mean; `liar` recalls place 0 on every revisit instead.
class Oracle : public SystemUnderTest {
 public:
  explicit Oracle(bool liar = false, bool number_itself = true) : liar_(liar), number_itself_(number_itself) {}
  std::string name() const override { return "oracle"; }
  PlaceDecision Process(const Observation& o) override {
    seen.push_back(o);
    const int key = static_cast<int>(cv::mean(o.slam_camera().bgr)[0]);
    PlaceDecision d;
    auto it = places_.find(key);
    if (it == places_.end()) {
      const int id = static_cast<int>(places_.size());
      places_[key] = id;
      d.new_place = true;
      d.place_id = number_itself_ ? id : -1;
    } else {
      d.place_id = liar_ ? 0 : it->second;
    }
    return d;
  }
  std::vector<Observation> seen;

 private:
  bool liar_, number_itself_;
  std::map<int, int> places_;
};

TEST(Observe, GivesTheRobotsViewWithoutCopyingPixels) {
  LineSource src;
  const sim::SensorFrame f = *src.Next();
  const Observation o = Observe(f, src.info(), 0, sim::OdometrySample{0.5, 0.1});
  EXPECT_EQ(o.stream_index, 0);
  EXPECT_DOUBLE_EQ(o.time_s, 0.0);
  EXPECT_EQ(o.info, &src.info());
  ASSERT_EQ(o.cameras.size(), 1u);
  EXPECT_EQ(o.cameras[0].bgr.data, f.cameras[0].bgr.data);  // shared, not copied
  EXPECT_FALSE(o.cameras[0].dropped);
  ASSERT_TRUE(o.odometry);
  EXPECT_DOUBLE_EQ(o.odometry->translation_m, 0.5);
  ASSERT_EQ(o.imu.size(), 1u);
  EXPECT_EQ(o.imu[0].gyro_rad_per_s, (std::array<double, 3>{1, 2, 3}));  // measured, not true
  EXPECT_EQ(o.imu[0].accel_m_per_s2, (std::array<double, 3>{4, 5, 6}));
}

TEST(Runner, ScoresAPerfectRecogniserAsPerfect) {
  Oracle oracle;
  const RunResult r = RunScenario(LineScenario(), oracle, LineOptions());
  EXPECT_EQ(r.system, "oracle");
  EXPECT_EQ(r.frames_simulated, 2 * kPlaces);
  ASSERT_EQ(r.records.size(), size_t(2 * kPlaces));
  ASSERT_TRUE(r.metrics.evaluation);
  const Confusion& c = r.metrics.evaluation->precision_recall.counts;
  EXPECT_EQ(c.tp, kPlaces);  // every second-lap frame recalls its own place
  EXPECT_EQ(c.fp, 0);
  EXPECT_EQ(c.fn, 0);
  EXPECT_DOUBLE_EQ(c.precision(), 1.0);
  EXPECT_DOUBLE_EQ(c.recall(), 1.0);
  EXPECT_DOUBLE_EQ(r.metrics.evaluation->loop_closure.recall, 1.0);
  EXPECT_FALSE(r.metrics.evaluation->map);  // the oracle has no map
  EXPECT_EQ(r.records[25].pass, 1);
  EXPECT_EQ(r.records[25].template_id, 5);
  EXPECT_FALSE(r.records[25].learnt);
  EXPECT_EQ(r.metrics.coverage.frames, 2 * kPlaces);
  EXPECT_EQ(r.metrics.coverage.decided, 2 * kPlaces);
  EXPECT_DOUBLE_EQ(r.metrics.coverage.decided_share(), 1.0);
}

TEST(Runner, ScoresWrongRecallsAsFalsePositives) {
  Oracle liar(/*liar=*/true);
  const RunResult r = RunScenario(LineScenario(), liar, LineOptions());
  const Confusion& c = r.metrics.evaluation->precision_recall.counts;
  EXPECT_EQ(c.tp, 1);  // place 0 itself
  EXPECT_EQ(c.fp, kPlaces - 1);
}

TEST(Runner, NumbersNewPlacesTheSystemLeavesUnnumbered) {
  Oracle numbered, unnumbered(false, /*number_itself=*/false);
  const RunResult a = RunScenario(LineScenario(), numbered, LineOptions());
  const RunResult b = RunScenario(LineScenario(), unnumbered, LineOptions());
  ASSERT_EQ(a.records.size(), b.records.size());
  for (size_t i = 0; i < a.records.size(); ++i) {
    EXPECT_EQ(a.records[i].template_id, b.records[i].template_id) << i;
    EXPECT_EQ(a.records[i].learnt, b.records[i].learnt) << i;
  }
  EXPECT_EQ(a.metrics.ToJson(false), b.metrics.ToJson(false));
}

TEST(Runner, CarriesTheOdometryOfADroppedFrameToTheNextOneTaken) {
  Oracle oracle;
  const RunResult r = RunScenario(LineScenario(), oracle, LineOptions(2, /*drop=*/5));
  EXPECT_EQ(r.frames_dropped, 1);
  ASSERT_EQ(oracle.seen.size(), size_t(2 * kPlaces - 1));
  EXPECT_DOUBLE_EQ(oracle.seen[4].odometry->translation_m, 1.0);
  EXPECT_EQ(oracle.seen[5].stream_index, 6);
  EXPECT_EQ(oracle.seen[5].frame, 5);  // numbered among the frames taken
  EXPECT_DOUBLE_EQ(oracle.seen[5].odometry->translation_m, 2.0);  // frames 5 and 6
  EXPECT_DOUBLE_EQ(oracle.seen[6].odometry->translation_m, 1.0);
  EXPECT_EQ(r.metrics.coverage.frames, 2 * kPlaces);
  EXPECT_EQ(r.metrics.coverage.dropped, 1);
  EXPECT_DOUBLE_EQ(r.metrics.coverage.decided_share(), double(2 * kPlaces - 1) / (2 * kPlaces));
}

TEST(Runner, ScoresALostRevisitFrameAsAMissOverAllFrames) {
  // Stream frame 25 (lap 2 at place 5) loses its image: a revisit the system never saw.
  Scenario s = LineScenario();
  s.bounds = {{"coverage.recall_all_frames", 0.99, 1e300}, {"precision_recall.recall", 0.99, 1e300}};
  Oracle oracle;
  const RunResult r = RunScenario(s, oracle, LineOptions(2, /*drop=*/25));
  ASSERT_EQ(r.lost.size(), 1u);
  EXPECT_EQ(r.lost[0].delivered_before, 25);
  EXPECT_EQ(r.lost[0].pass, 1);
  EXPECT_DOUBLE_EQ(r.lost[0].truth->x_m, 5);
  const CoverageResult& c = r.metrics.evaluation->coverage.value();
  EXPECT_EQ(c.frames_delivered, 2 * kPlaces - 1);
  EXPECT_EQ(c.frames_lost, 1);
  EXPECT_EQ(c.lost_revisit_frames, 1);
  EXPECT_DOUBLE_EQ(r.metrics.evaluation->precision_recall.counts.recall(), 1.0);  // delivered frames
  EXPECT_DOUBLE_EQ(c.recall_all_frames, double(kPlaces - 1) / kPlaces);
  EXPECT_DOUBLE_EQ(c.loop_closure_recall_all_frames, double(kPlaces - 1) / kPlaces);
  // metrics.json names it, and a bound on it fails where the papers' recall passes.
  EXPECT_EQ(r.metrics.ToJson(false)["coverage"]["frames_lost"], 1);
  ASSERT_EQ(r.bounds.size(), 2u);
  EXPECT_FALSE(r.bounds[0].pass);
  EXPECT_DOUBLE_EQ(r.bounds[0].value, double(kPlaces - 1) / kPlaces);
  EXPECT_TRUE(r.bounds[1].pass);
}

TEST(Runner, ChecksBoundsAgainstTheMetricsAndObserversExtras) {
  struct Extra : RunObserver {
    int decided = 0;
    void FrameDecided(const FrameContext& c) override {
      EXPECT_DOUBLE_EQ(c.record.truth->x_m, c.frame.vehicle.x_m);  // observers see the truth
      ++decided;
    }
    void AddMetrics(const RunResult&, nlohmann::json* extra) override { (*extra)["custom"] = {{"value", 7}}; }
  } extra;
  Scenario s = LineScenario();
  s.bounds = {{"precision_recall.precision", 0.99, 1e300}, {"custom.value", -1e300, 5}};
  Oracle oracle;
  const RunResult r = RunScenario(s, oracle, LineOptions(), {&extra});
  EXPECT_EQ(extra.decided, 2 * kPlaces);
  ASSERT_EQ(r.bounds.size(), 2u);
  EXPECT_TRUE(r.bounds[0].pass);
  EXPECT_FALSE(r.bounds[1].pass);
  EXPECT_DOUBLE_EQ(r.bounds[1].value, 7);
  EXPECT_FALSE(r.bounds_pass);
}

TEST(Runner, StopsAtMaxFramesAndOnTheStopFlag) {
  Oracle a;
  RunnerOptions o = LineOptions();
  o.max_frames = 7;
  EXPECT_EQ(RunScenario(LineScenario(), a, o).records.size(), 7u);
  std::atomic<bool> stop{true};
  Oracle b;
  o.max_frames = -1;
  o.stop = &stop;
  EXPECT_THROW(RunScenario(LineScenario(), b, o), std::runtime_error);  // nothing taken
}

TEST(Runner, ScoreRecordsScoresPlainArraysAsTheRunnerDoes) {
  Oracle oracle;
  const RunResult r = RunScenario(LineScenario(), oracle, LineOptions());
  std::vector<std::optional<TruthPose>> truth;
  std::vector<double> t;
  std::vector<int> passes;
  for (const auto& rec : r.records) {
    truth.push_back(rec.truth);
    t.push_back(rec.timestamp_s);
    passes.push_back(rec.pass);
  }
  const auto records = ScoreRecords(r.decisions, truth, t, passes);
  EvaluationResult e = Evaluate(records, std::nullopt, IndoorConfig());
  e.coverage = EvaluateCoverage(records, {}, e);  // the runner's, with no frame lost
  EXPECT_EQ(ToJson(e), ToJson(*r.metrics.evaluation));
  EXPECT_THROW(ScoreRecords(r.decisions, truth, {}, {}), std::invalid_argument);
}

TEST(RatSlamSystem, ThroughTheRunnerEqualsThePipelineDrivenByHand) {
  SlamSetup slam;
  slam.params = ratslam::AerialPreset();
  slam.odometry = "wheel";
  RatSlamSystem system(slam);
  std::vector<ratslam::FrameResult> via_runner;
  struct Keep : RunObserver {
    const RatSlamSystem& system;
    std::vector<ratslam::FrameResult>& out;
    Keep(const RatSlamSystem& sys, std::vector<ratslam::FrameResult>& results) : system(sys), out(results) {}
    void FrameDecided(const FrameContext&) override { out.push_back(system.last_result()); }
  } keep(system, via_runner);
  const RunResult r = RunScenario(LineScenario(), system, LineOptions(2, 5), {&keep});

  ratslam::Pipeline by_hand(slam.params);
  LineSource src(2, 5);
  double pending = 0;
  size_t n = 0;
  while (auto f = src.Next()) {
    pending += f->odometry->translation_m;
    if (f->cameras[0].bgr.empty()) continue;
    ratslam::FrameInput in;
    in.timestamp_s = f->time_s;
    in.image = f->cameras[0].bgr;
    in.odometry = ratslam::Odometry{pending, 0};
    pending = 0;
    const ratslam::FrameResult h = by_hand.Process(in);
    ASSERT_LT(n, via_runner.size());
    EXPECT_EQ(h.view.id, via_runner[n].view.id) << n;
    EXPECT_EQ(h.experience_id, via_runner[n].experience_id) << n;
    EXPECT_EQ(h.map_x_m, via_runner[n].map_x_m) << n;
    EXPECT_EQ(r.records[n].template_id, h.view.id);
    EXPECT_EQ(r.records[n].learnt, h.view.learnt);
    ++n;
  }
  EXPECT_EQ(n, via_runner.size());
  ASSERT_TRUE(r.metrics.evaluation->map);  // RatSLAM's map is scored
  EXPECT_EQ(r.metrics.evaluation->map->experiences, by_hand.experience_map().size());
}

TEST(RatSlamSystem, WithFusionTheRunnerScoresTheFusionMeasures) {
  Scenario s = LineScenario();
  s.slam.params = ratslam::AerialPreset();
  s.slam.odometry = "wheel";
  s.slam.params.fusion.enabled = true;
  s.slam.params.fusion.sensors = ratslam::ParseSensors("camera:12:0.1:255");
  s.bounds = {{"fusion.lit.frames", 2 * kPlaces, 1e300}, {"fusion.dark.frames", -1e300, 0}};
  RatSlamSystem system(s.slam);
  const RunResult r = RunScenario(s, system, LineOptions(2, /*drop=*/5));
  ASSERT_TRUE(r.metrics.fusion);
  const FusionMetrics& f = *r.metrics.fusion;
  EXPECT_EQ(f.frames, 2 * kPlaces);  // with fusion and wheel odometry the dropped frame is taken
  EXPECT_EQ(f.lit.frames, 2 * kPlaces);
  EXPECT_EQ(f.dark.frames, 0);
  EXPECT_TRUE(std::isnan(f.dark_recall));  // no dark frames
  ASSERT_EQ(f.lit.mean_weight.size(), 1u);
  EXPECT_EQ(f.lit.mean_weight[0].first, "camera");
  EXPECT_GT(f.super_templates, 0);
  EXPECT_EQ(f.super_templates_lit, f.super_templates);
  EXPECT_TRUE(r.bounds_pass);  // fusion.* paths resolve against the typed measures
  EXPECT_EQ(r.metrics.ToJson(true)["fusion"], ToJson(f));
}

TEST(SeqSlamSystem, RunsOnTheSameFramesWithoutAMap) {
  ratslam::SeqSlamParams p;
  p.sequence_length = 3;
  p.exclude_recent = 5;
  p.uniqueness_window = 1;
  p.contrast_window = 3;
  SeqSlamSystem system(p);
  const RunResult r = RunScenario(LineScenario(), system, LineOptions());
  EXPECT_EQ(r.system, "seqslam");
  EXPECT_EQ(r.records.size(), size_t(2 * kPlaces));
  EXPECT_FALSE(r.metrics.evaluation->map);
  EXPECT_TRUE(r.records[0].learnt);
  EXPECT_EQ(system.seqslam().templates(), 2 * kPlaces);  // every frame is stored
}

}  // namespace
}  // namespace ratsim::scenarios
