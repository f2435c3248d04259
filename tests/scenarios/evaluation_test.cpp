#include "ratsim/scenarios/evaluation.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>

#include <gtest/gtest.h>

#include "ratsim/geometry/angles.h"

namespace ratsim::scenarios {
namespace {

using geometry::Circle;
using geometry::FitSimilarity;
using geometry::kPi;
using geometry::MinBoundingCircle;
using geometry::Similarity2;

FrameRecord Frame(int64_t i, double t, double x, double y, double yaw, int tmpl, bool learnt, int pass = -1) {
  FrameRecord f;
  f.frame = i;
  f.timestamp_s = t;
  f.truth = TruthPose{x, y, yaw};
  f.template_id = tmpl;
  f.learnt = learnt;
  f.pass = pass;
  return f;
}

// Pass 0 drives x = 0..n-1 m at 1 m/s and learns template i at frame i. Pass 1 starts 100 s later
// and drives the same line (offset y, direction `yaw1`), recalling the template learnt there.
std::vector<FrameRecord> TwoPass(int n = 100, double y1 = 0, bool reverse = false) {
  std::vector<FrameRecord> f;
  for (int i = 0; i < n; ++i) f.push_back(Frame(i, i, i, 0, 0, i, true, 0));
  for (int k = 0; k < n; ++k) {
    const int x = reverse ? n - 1 - k : k;
    f.push_back(Frame(n + k, n + 100 + k, x, y1, reverse ? kPi : 0, x, false, 1));
  }
  return f;
}

TEST(PrecisionRecall, FirstPassIsTrueNegativesOnly) {
  auto frames = TwoPass();
  frames.resize(100);
  const auto r = EvaluatePrecisionRecall(frames, RoadConfig());
  EXPECT_EQ(r.counts.tn, 100);
  EXPECT_EQ(r.counts.tp + r.counts.fp + r.counts.fn, 0);
  EXPECT_TRUE(std::isnan(r.counts.precision()));
}

TEST(PrecisionRecall, ExactRepeatIsPerfect) {
  const auto r = EvaluatePrecisionRecall(TwoPass(), RoadConfig());
  EXPECT_EQ(r.counts.tp, 100);
  EXPECT_EQ(r.counts.tn, 100);
  EXPECT_EQ(r.counts.fp, 0);
  EXPECT_EQ(r.counts.fn, 0);
  EXPECT_DOUBLE_EQ(r.counts.precision(), 1.0);
  EXPECT_DOUBLE_EQ(r.counts.recall(), 1.0);
  EXPECT_EQ(r.frames[150], FrameClass::kTruePositive);
  EXPECT_EQ(r.frames[50], FrameClass::kTrueNegative);
}

TEST(PrecisionRecall, OneFalseRecallCostsExactlyOneOverTpPlusOne) {
  auto frames = TwoPass();
  frames[150].template_id = 10;  // learnt at x = 10, recalled at x = 50: 40 m > 25 m
  const auto r = EvaluatePrecisionRecall(frames, RoadConfig());
  EXPECT_EQ(r.frames[150], FrameClass::kFalsePositive);
  EXPECT_EQ(r.counts.tp, 99);
  EXPECT_EQ(r.counts.fp, 1);
  EXPECT_DOUBLE_EQ(r.counts.precision(), 1.0 - 1.0 / double(r.counts.tp + 1));
  EXPECT_DOUBLE_EQ(r.counts.recall(), 1.0);
}

TEST(PrecisionRecall, LearningOnTheRepeatIsFalseNegative) {
  auto frames = TwoPass();
  frames[160].template_id = 1000;
  frames[160].learnt = true;
  const auto r = EvaluatePrecisionRecall(frames, RoadConfig());
  EXPECT_EQ(r.frames[160], FrameClass::kFalseNegative);
  EXPECT_EQ(r.counts.fn, 1);
  EXPECT_EQ(r.counts.tp, 99);
  EXPECT_DOUBLE_EQ(r.counts.recall(), 99.0 / 100.0);
  EXPECT_DOUBLE_EQ(r.counts.precision(), 1.0);
}

TEST(PrecisionRecall, WithoutPassesTheTimeGapDecidesRevisits) {
  auto frames = TwoPass();
  for (auto& f : frames) f.pass = -1;
  frames[160].template_id = 1000;
  frames[160].learnt = true;
  auto r = EvaluatePrecisionRecall(frames, RoadConfig());
  EXPECT_EQ(r.counts.tn, 100);  // the last 30 s are not a "previous visit"
  EXPECT_EQ(r.counts.fn, 1);
  EvaluationConfig c = RoadConfig();
  c.revisit_gap_s = 1000;  // nothing is old enough
  r = EvaluatePrecisionRecall(frames, c);
  EXPECT_EQ(r.counts.fn, 0);
  EXPECT_EQ(r.counts.tn, 101);
}

TEST(PrecisionRecall, HeadingToleranceMatters) {
  const auto frames = TwoPass(100, 0, /*reverse=*/true);
  auto r = EvaluatePrecisionRecall(frames, RoadConfig());  // 30 deg
  EXPECT_EQ(r.counts.fp, 100);
  EXPECT_EQ(r.counts.tp, 0);
  r = EvaluatePrecisionRecall(frames, AerialConfig());  // 5 m, heading ignored
  EXPECT_EQ(r.counts.tp, 100);
  EXPECT_EQ(r.counts.fp, 0);
}

TEST(PrecisionRecall, SkipsCorruptedAndTruthlessFrames) {
  auto frames = TwoPass();
  frames[120].corrupted = true;
  frames[121].truth.reset();
  frames[122].template_id = -1;
  frames[30].truth.reset();  // template 30 learnt without truth: its recall is unclassified
  const auto r = EvaluatePrecisionRecall(frames, RoadConfig());
  EXPECT_EQ(r.frames[120], FrameClass::kSkipped);
  EXPECT_EQ(r.frames[121], FrameClass::kSkipped);
  EXPECT_EQ(r.frames[122], FrameClass::kSkipped);
  EXPECT_EQ(r.frames[130], FrameClass::kSkipped);
  EXPECT_EQ(r.counts.skipped, 5);
  EXPECT_EQ(r.counts.tp, 96);
}

TEST(ErrorRecall, RecallErrorAndFiveMetreRule) {
  auto frames = TwoPass(100, 2.0);  // the second pass runs 2 m to the side
  frames[150].template_id = 44;     // 6 m off: FP
  const auto r = EvaluateErrorRecall(frames, RoadConfig());
  EXPECT_EQ(r.counts.tp, 99);
  EXPECT_EQ(r.counts.fp, 1);
  EXPECT_EQ(r.counts.tn, 100);
  EXPECT_NEAR(r.recall_error_m[150], std::hypot(6.0, 2.0), 1e-12);
  EXPECT_NEAR(r.mean_error_tp_m, 2.0, 1e-12);
  EXPECT_NEAR(r.mean_error_m, (99 * 2.0 + std::hypot(6.0, 2.0)) / 100, 1e-12);
  EXPECT_NEAR(r.max_error_m, std::hypot(6.0, 2.0), 1e-12);
  EXPECT_TRUE(std::isnan(r.recall_error_m[10]));
}

TEST(ErrorRecall, TemplateAreaIsBoundingCircleOfRecalls) {
  std::vector<FrameRecord> f;
  f.push_back(Frame(0, 0, 0, 0, 0, 7, true));
  // Template 7 recalled at three points of a circle of radius 3 around (10, 0).
  for (int k = 0; k < 3; ++k) {
    const double a = 2 * kPi * k / 3;
    f.push_back(Frame(1 + k, 100 + k, 10 + 3 * std::cos(a), 3 * std::sin(a), 0, 7, false));
  }
  // Template 8 recalled twice, 2 m apart; template 9 once (not averaged).
  f.push_back(Frame(4, 200, 50, 0, 0, 8, true));
  f.push_back(Frame(5, 300, 50, 0, 0, 8, false));
  f.push_back(Frame(6, 301, 52, 0, 0, 8, false));
  f.push_back(Frame(7, 400, 80, 0, 0, 9, true));
  f.push_back(Frame(8, 500, 80, 0, 0, 9, false));
  const auto r = EvaluateErrorRecall(f, RoadConfig());
  EXPECT_EQ(r.templates, 3);
  EXPECT_EQ(r.templates_recalled_twice, 2);
  EXPECT_NEAR(r.mean_template_radius_m, (3.0 + 1.0) / 2, 1e-9);
}

TEST(BoundingCircle, ThreePointsOnACircle) {
  std::vector<std::array<double, 2>> p;
  for (int k = 0; k < 3; ++k) {
    const double a = 0.3 + 2 * kPi * k / 3;
    p.push_back({1 + 5 * std::cos(a), 2 + 5 * std::sin(a)});
  }
  const Circle c = MinBoundingCircle(p);
  EXPECT_NEAR(c.cx, 1, 1e-9);
  EXPECT_NEAR(c.cy, 2, 1e-9);
  EXPECT_NEAR(c.r, 5, 1e-9);
}

TEST(BoundingCircle, ObtuseTriangleUsesLongestSide) {
  const Circle c = MinBoundingCircle({{0, 0}, {10, 0}, {5, 1}});
  EXPECT_NEAR(c.cx, 5, 1e-12);
  EXPECT_NEAR(c.cy, 0, 1e-12);
  EXPECT_NEAR(c.r, 5, 1e-12);
}

TEST(BoundingCircle, CollinearPoints) {
  const Circle c = MinBoundingCircle({{0, 0}, {1, 1}, {5, 5}, {3, 3}, {2, 2}, {5, 5}});
  EXPECT_NEAR(c.cx, 2.5, 1e-12);
  EXPECT_NEAR(c.cy, 2.5, 1e-12);
  EXPECT_NEAR(c.r, std::hypot(2.5, 2.5), 1e-12);
}

TEST(BoundingCircle, SquareWithInteriorPoints) {
  std::vector<std::array<double, 2>> p = {{1, 1}, {-1, 1}, {-1, -1}, {1, -1}};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.99, 0.99);
  for (int i = 0; i < 200; ++i) p.push_back({u(rng), u(rng)});
  const Circle c = MinBoundingCircle(p);
  EXPECT_NEAR(c.cx, 0, 1e-12);
  EXPECT_NEAR(c.cy, 0, 1e-12);
  EXPECT_NEAR(c.r, std::sqrt(2.0), 1e-12);
}

TEST(BoundingCircle, DegenerateInputs) {
  EXPECT_EQ(MinBoundingCircle({}).r, 0);
  const Circle one = MinBoundingCircle({{3, 4}});
  EXPECT_EQ(one.r, 0);
  EXPECT_EQ(one.cx, 3);
  const Circle same = MinBoundingCircle({{3, 4}, {3, 4}, {3, 4}});
  EXPECT_NEAR(same.r, 0, 1e-12);
}

// Against brute force: the smallest circle over all pairs and triples that contains everything.
TEST(BoundingCircle, MatchesBruteForceOnRandomSets) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0, 10);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<std::array<double, 2>> p(12);
    for (auto& q : p) q = {g(rng), g(rng)};
    double best = 1e300;
    auto consider = [&](const Circle& c) {
      for (const auto& q : p) {
        if (std::hypot(q[0] - c.cx, q[1] - c.cy) > c.r + 1e-9) return;
      }
      best = std::min(best, c.r);
    };
    for (size_t i = 0; i < p.size(); ++i) {
      for (size_t j = i + 1; j < p.size(); ++j) {
        consider(MinBoundingCircle({p[i], p[j]}));
        for (size_t k = j + 1; k < p.size(); ++k) consider(MinBoundingCircle({p[i], p[j], p[k]}));
      }
    }
    EXPECT_NEAR(MinBoundingCircle(p).r, best, 1e-9) << "trial " << trial;
  }
}

TEST(Similarity, AlignmentRecoversKnownTransformWithZeroError) {
  // Truth = 2 R(30 deg) map + (5, -3): the map is the truth seen through the inverse.
  const double s = 2, a = kPi / 6, tx = 5, ty = -3;
  std::vector<FrameRecord> frames;
  MapRecord map;
  for (int i = 0; i < 40; ++i) {
    const double x = 3 * std::cos(i * 0.3) + i * 0.5, y = 2 * std::sin(i * 0.2);
    frames.push_back(Frame(i, i, x, y, 0, i, true));
    const double u = x - tx, v = y - ty;
    const double mx = (std::cos(-a) * u - std::sin(-a) * v) / s, my = (std::sin(-a) * u + std::cos(-a) * v) / s;
    map.experiences.push_back({mx, my, i});
    if (i > 0) map.links.emplace_back(i - 1, i);
  }
  const auto r = EvaluateMap(frames, map, RoadConfig());
  EXPECT_NEAR(r.alignment.scale, s, 1e-9);
  EXPECT_NEAR(r.alignment.angle_rad, a, 1e-9);
  EXPECT_NEAR(r.alignment.tx, tx, 1e-9);
  EXPECT_NEAR(r.alignment.ty, ty, 1e-9);
  EXPECT_NEAR(r.rms_error_m, 0, 1e-9);
  EXPECT_NEAR(r.max_error_m, 0, 1e-9);
  EXPECT_EQ(r.aligned_experiences, 40);
  EXPECT_EQ(r.odometric_links, 39);
  EXPECT_EQ(r.loop_links, 0);
}

TEST(EvaluationMap, SeparatesLoopClosureFromOdometricLinks) {
  // A 100-frame loop on a circle of radius 10; an experience every 5 frames.
  std::vector<FrameRecord> frames;
  MapRecord map;
  for (int i = 0; i < 100; ++i) {
    const double a = 2 * kPi * i / 100;
    frames.push_back(Frame(i, i, 10 * std::cos(a), 10 * std::sin(a), a + kPi / 2, i, true));
    if (i % 5 == 0) {
      map.experiences.push_back({10 * std::cos(a), 10 * std::sin(a), i});
      if (map.experiences.size() > 1) map.links.emplace_back(int(map.experiences.size()) - 2, int(map.experiences.size()) - 1);
    }
  }
  map.links.emplace_back(19, 0);  // frame 95 -> frame 0: true loop closure (~3.1 m)
  map.links.emplace_back(10, 0);  // frame 50 -> frame 0: 20 m apart, wrong
  map.links.emplace_back(3, 42);  // unknown end
  EvaluationConfig c = RoadConfig();
  c.loop_link_min_frames = 20;
  const auto r = EvaluateMap(frames, map, c);
  EXPECT_EQ(r.experiences, 20);
  EXPECT_EQ(r.links, 22);
  EXPECT_EQ(r.links_unknown, 1);
  EXPECT_EQ(r.odometric_links, 19);
  EXPECT_EQ(r.odometric_links_correct, 19);
  EXPECT_EQ(r.loop_links, 2);
  EXPECT_EQ(r.loop_links_correct, 1);
  EXPECT_NEAR(r.link_tolerance_m, 2 * 2 * 10 * std::sin(kPi / 20), 1e-9);
  EXPECT_DOUBLE_EQ(r.loop_correct_share, 0.5);
}

// Two passes over a 200-frame arc. Lap 1 recalls lap 0's templates for its first half; in its
// second half it learns every other frame and recalls that fresh template on the next one.
std::vector<FrameRecord> TwoLaps(bool passes) {
  std::vector<FrameRecord> f;
  const int n = 200;
  auto pos = [&](int k, double* x, double* y, double* yaw) {
    const double a = 1.5 * kPi * k / n;  // three quarters: the ends do not meet
    *x = 50 * std::cos(a);
    *y = 50 * std::sin(a);
    *yaw = a + kPi / 2;
  };
  double x, y, yaw;
  for (int k = 0; k < n; ++k) {
    pos(k, &x, &y, &yaw);
    f.push_back(Frame(k, k, x, y, yaw, k, true, passes ? 0 : -1));
  }
  int next = 1000;
  for (int k = 0; k < n; ++k) {
    pos(k, &x, &y, &yaw);
    if (k < n / 2) {
      f.push_back(Frame(n + k, n + k, x, y, yaw, k, false, passes ? 1 : -1));
    } else if (k % 2 == 0) {
      f.push_back(Frame(n + k, n + k, x, y, yaw, next++, true, passes ? 1 : -1));
    } else {
      f.push_back(Frame(n + k, n + k, x, y, yaw, next - 1, false, passes ? 1 : -1));
    }
  }
  return f;
}

TEST(LoopClosureRecall, CountsOnlyTemplatesOfAnEarlierPass) {
  EvaluationConfig c = RoadConfig();
  c.pr_distance_m = 5;
  for (bool passes : {true, false}) {
    const auto frames = TwoLaps(passes);
    const auto lc = EvaluateLoopClosure(frames, c);
    EXPECT_EQ(lc.used_passes, passes);
    EXPECT_EQ(lc.revisit_frames, 200);
    EXPECT_EQ(lc.recalled_earlier, 100);
    EXPECT_DOUBLE_EQ(lc.recall, 0.5);
    // The papers' rule counts the fresh same-lap recalls as TPs, the fresh templates as FNs.
    const auto pr = EvaluatePrecisionRecall(frames, c);
    EXPECT_EQ(pr.counts.tp, 150);
    EXPECT_EQ(pr.counts.fn, 50);
    EXPECT_EQ(pr.counts.fp, 0);
  }
}

TEST(SweepPrecisionRecall, AucAndRecallAtPrecision) {
  const std::vector<TrialPoint> trials = {
      {"td=0.03", 1.0, 0.2, 0.5, 1.0},
      {"td=0.05", 0.8, 0.6, 1.0, 2.0},
      {"td=0.04", 0.9, 0.4, 0.7, 1.5},
      {"td=0.07", 0.5, 1.0, 3.0, 8.0},
      {"bad", std::nan(""), 0.9, 0, 0},
  };
  const auto s = SummarizeSweep(trials, 0.85);
  // Sorted by recall: (0.2, 1.0), (0.4, 0.9), (0.6, 0.8), (1.0, 0.5).
  EXPECT_NEAR(s.pr_auc, 0.2 * 0.95 + 0.2 * 0.85 + 0.4 * 0.65, 1e-12);
  EXPECT_DOUBLE_EQ(s.recall_min, 0.2);
  EXPECT_DOUBLE_EQ(s.recall_max, 1.0);
  EXPECT_TRUE(s.found);
  EXPECT_DOUBLE_EQ(s.recall_at_precision, 0.4);
  EXPECT_EQ(s.best_label, "td=0.04");
  EXPECT_FALSE(SummarizeSweep(trials, 1.01).found);
  EXPECT_EQ(ToJson(s)["best_label"], "td=0.04");
}

TEST(Evaluation, JsonHasEveryPart) {
  auto frames = TwoPass();
  MapRecord map;
  map.experiences = {{0, 0, 0}, {10, 0, 10}};
  map.links = {{0, 1}};
  const auto r = Evaluate(frames, map, RoadConfig());
  const auto j = ToJson(r, true);
  EXPECT_EQ(j["precision_recall"]["tp"], 100);
  EXPECT_EQ(j["precision_recall"]["frames"].get<std::string>().size(), frames.size());
  EXPECT_EQ(j["map"]["experiences"], 2);
  EXPECT_TRUE(j["loop_closure"]["recall"].is_number());
  EXPECT_FALSE(ToJson(r).contains("frames") && ToJson(r)["precision_recall"].contains("frames"));
}

TEST(Evaluation, FromPipelineResults) {
  ratslam::FrameResult a, b;
  a.frame = 3;
  a.view.id = 5;
  a.view.learnt = true;
  a.experience_id = 0;
  a.experience_created = true;
  b.frame = 4;
  b.view.id = 5;
  b.experience_id = 1;
  b.experience_created = true;
  const FrameRecord f = ToFrameRecord(a, TruthPose{1, 2, 0}, 2);
  EXPECT_EQ(f.template_id, 5);
  EXPECT_TRUE(f.learnt);
  EXPECT_EQ(f.pass, 2);
  EXPECT_EQ(ExperienceCreationFrames({a, b}), (std::vector<int64_t>{3, 4}));
}

TEST(Evaluation, TwentyThousandFramesAreFast) {
  // Two 10k-frame laps of a 2 km loop at 10 Hz, with noise in which template is recalled.
  const int n = 10000;
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> jitter(-30, 30);
  std::vector<FrameRecord> frames;
  MapRecord map;
  for (int lap = 0; lap < 2; ++lap) {
    for (int k = 0; k < n; ++k) {
      const double a = 2 * kPi * k / n;
      const double x = 318 * std::cos(a), y = 318 * std::sin(a);
      const int64_t i = int64_t(lap) * n + k;
      const bool learn = lap == 0 ? k % 5 == 0 : k % 50 == 0;
      const int tmpl = learn ? int(i) : std::max(0, (lap == 0 ? k - k % 5 : k + jitter(rng)) / 5 * 5);
      frames.push_back(Frame(i, 0.1 * double(i), x, y, a + kPi / 2, tmpl, learn, lap));
      if (k % 10 == 0) {
        map.experiences.push_back({x, y, i});
        if (map.experiences.size() > 1) map.links.emplace_back(int(map.experiences.size()) - 2, int(map.experiences.size()) - 1);
      }
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = Evaluate(frames, map, RoadConfig());
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("Evaluate on %zu frames: %.3f s\n", frames.size(), s);
  EXPECT_GT(r.precision_recall.counts.tp, 0);
  EXPECT_GT(r.loop_closure.revisit_frames, 9000);
  EXPECT_LT(s, 5.0);  // generous: sanitizer and debug builds; see docs/evaluation.md for figures
}

TEST(EvaluationConfigJson, RoundTripsAndRejectsWhatItDoesNotKnow) {
  EvaluationConfig c = IndoorConfig();
  c.revisit_gap_path_m = 7;
  c.loop_link_min_frames = 12;
  const EvaluationConfig back = EvaluationConfigFromJson(ToJson(c), "e.json");
  EXPECT_EQ(back.pr_distance_m, c.pr_distance_m);
  EXPECT_NEAR(back.pr_heading_rad, c.pr_heading_rad, 1e-15);
  EXPECT_EQ(back.er_distance_m, c.er_distance_m);
  EXPECT_EQ(back.revisit_gap_s, c.revisit_gap_s);
  EXPECT_EQ(back.revisit_gap_path_m, 7);
  EXPECT_EQ(back.loop_gap_s, c.loop_gap_s);
  EXPECT_EQ(back.loop_link_min_frames, 12);
  // Missing keys keep the defaults given.
  EXPECT_EQ(EvaluationConfigFromJson(nlohmann::json::object(), "e.json", c).pr_distance_m, c.pr_distance_m);

  const auto error = [](const nlohmann::json& j) {
    try {
      EvaluationConfigFromJson(j, "e.json");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error({{"pr_distance_mm", 1}}), "e.json: pr_distance_mm: unknown key");
  EXPECT_EQ(error({{"pr_distance_m", "1"}}), "e.json: pr_distance_m: not a number");
  EXPECT_EQ(error({{"pr_distance_m", 0}}), "e.json: pr_distance_m: must be > 0");
  EXPECT_EQ(error({{"revisit_gap_s", -1}}), "e.json: revisit_gap_s: must be >= 0");
  EXPECT_EQ(error({{"loop_link_min_frames", 2.5}}), "e.json: loop_link_min_frames: must be a whole number >= 0");
  EXPECT_EQ(error(nlohmann::json::array()), "e.json: not a JSON object");
}

// A stream split at the frames the system never saw: the rest delivered, `lost` frames with their
// truth, as the runner collects them.
struct SplitStream {
  std::vector<FrameRecord> delivered;
  std::vector<LostFrame> lost;
};
SplitStream Lose(const std::vector<FrameRecord>& stream, const std::function<bool(const FrameRecord&)>& lost) {
  SplitStream out;
  for (const FrameRecord& f : stream) {
    if (lost(f)) {
      out.lost.push_back({int64_t(out.delivered.size()), f.timestamp_s, f.truth, f.pass, f.scored});
    } else {
      out.delivered.push_back(f);
      out.delivered.back().frame = int64_t(out.delivered.size() - 1);
    }
  }
  return out;
}

CoverageResult Coverage(const SplitStream& s, const EvaluationConfig& config) {
  return EvaluateCoverage(s.delivered, s.lost, Evaluate(s.delivered, std::nullopt, config));
}

TEST(Coverage, WithoutLostFramesBothRecallsAreTheSame) {
  auto frames = TwoPass();
  for (int k = 0; k < 10; ++k) {  // pass 1 learns anew at x = 20..29 m: 10 FN
    frames[size_t(120 + k)].template_id = 500 + k;
    frames[size_t(120 + k)].learnt = true;
  }
  const EvaluationResult r = Evaluate(frames, std::nullopt, IndoorConfig());
  const CoverageResult c = EvaluateCoverage(frames, {}, r);
  EXPECT_EQ(c.frames_delivered, 200);
  EXPECT_EQ(c.frames_lost, 0);
  EXPECT_EQ(c.lost_revisit_frames, 0);
  EXPECT_DOUBLE_EQ(r.precision_recall.counts.recall(), 0.9);  // 90 TP, 10 FN
  EXPECT_EQ(c.recall_all_frames, r.precision_recall.counts.recall());  // bit for bit
  EXPECT_EQ(c.loop_closure_recall_all_frames, r.loop_closure.recall);
}

TEST(Coverage, LostRevisitFramesCountAsMisses) {
  // Pass 1 loses 20 frames (x = 10..29 m), each exactly where pass 0 was: 20 lost revisits. The
  // 80 delivered pass-1 frames all recall: recall 1 over delivered frames, 80 / 100 over all.
  const SplitStream s = Lose(TwoPass(), [](const FrameRecord& f) { return f.pass == 1 && f.truth->x_m >= 10 && f.truth->x_m < 30; });
  const EvaluationResult r = Evaluate(s.delivered, std::nullopt, IndoorConfig());
  EXPECT_DOUBLE_EQ(r.precision_recall.counts.recall(), 1.0);
  EXPECT_DOUBLE_EQ(r.loop_closure.recall, 1.0);
  const CoverageResult c = EvaluateCoverage(s.delivered, s.lost, r);
  EXPECT_EQ(c.frames_delivered, 180);
  EXPECT_EQ(c.frames_lost, 20);
  EXPECT_EQ(c.lost_revisit_frames, 20);
  EXPECT_EQ(c.lost_loop_revisit_frames, 20);
  EXPECT_DOUBLE_EQ(c.recall_all_frames, 80.0 / 100.0);
  EXPECT_DOUBLE_EQ(c.loop_closure_recall_all_frames, 80.0 / 100.0);
}

TEST(Coverage, APlaceSeenOnlyOnLostFramesIsNoRevisit) {
  // Pass 0 loses x = 40..59 m, so pass 1 learns new places there (1 m tolerance: x = 40 is 1 m
  // from x = 39, not within). Pass 1 loses x = 50..54 (never seen: no revisit) and x = 10..14
  // (seen on pass 0: 5 revisits). 75 pass-1 frames recall: 75 / 80 over all frames.
  auto stream = TwoPass();
  for (auto& f : stream) {
    if (f.pass == 1 && f.truth->x_m >= 40 && f.truth->x_m < 60) {
      f.template_id = 1000 + int(f.truth->x_m);
      f.learnt = true;
    }
  }
  const SplitStream s = Lose(stream, [](const FrameRecord& f) {
    const double x = f.truth->x_m;
    return f.pass == 0 ? x >= 40 && x < 60 : (x >= 50 && x < 55) || (x >= 10 && x < 15);
  });
  const EvaluationResult r = Evaluate(s.delivered, std::nullopt, IndoorConfig());
  EXPECT_EQ(r.precision_recall.counts.tp, 75);
  EXPECT_EQ(r.precision_recall.counts.fn, 0);
  EXPECT_EQ(r.precision_recall.counts.tn, 80 + 15);
  const CoverageResult c = EvaluateCoverage(s.delivered, s.lost, r);
  EXPECT_EQ(c.frames_delivered, 170);
  EXPECT_EQ(c.frames_lost, 30);
  EXPECT_EQ(c.lost_revisit_frames, 5);
  EXPECT_DOUBLE_EQ(c.recall_all_frames, 75.0 / 80.0);
  EXPECT_DOUBLE_EQ(c.loop_closure_recall_all_frames, 75.0 / 80.0);
}

TEST(Coverage, WithoutPassesALostFrameIsARevisitAfterTheGap) {
  // Out along x = 0..49 m and back at 1 m/s, no pass indices, every frame back recalling the
  // template learnt there: the frame back at x (t = 99 - x) revisits x only when
  // 99 - 2 x >= 30 s (revisit_gap_s, loop_gap_s). Lost on the way back: x = 39..30, of which
  // x = 34..30 are revisits.
  std::vector<FrameRecord> stream;
  for (int t = 0; t < 100; ++t) {
    const int x = t < 50 ? t : 99 - t;
    stream.push_back(Frame(t, t, x, 0, t < 50 ? 0 : kPi, x, t < 50));
  }
  EvaluationConfig config = IndoorConfig();
  config.pr_heading_rad = kPi;  // the way back faces the other way
  const SplitStream s = Lose(stream, [](const FrameRecord& f) { return f.timestamp_s >= 60 && f.timestamp_s < 70; });
  const CoverageResult c = Coverage(s, config);
  EXPECT_EQ(c.frames_lost, 10);
  EXPECT_EQ(c.lost_revisit_frames, 5);
  EXPECT_EQ(c.lost_loop_revisit_frames, 5);
  // Precision-recall: all 40 delivered frames back are TP (a recall needs no gap): 40 / 45.
  EXPECT_DOUBLE_EQ(c.recall_all_frames, 40.0 / 45.0);
  // Loop closure: 30 delivered revisits (x = 29..0), all recalled: 30 / 35.
  EXPECT_DOUBLE_EQ(c.loop_closure_recall_all_frames, 30.0 / 35.0);
}

TEST(Coverage, LostFramesOfAPhaseLearntFirstAreNotCounted) {
  auto stream = TwoPass();
  for (auto& f : stream) f.scored = f.pass == 1;  // pass 0 is the `after` phase
  const SplitStream s = Lose(stream, [](const FrameRecord& f) { return int(f.truth->x_m) % 10 == 0; });
  const CoverageResult c = Coverage(s, IndoorConfig());
  EXPECT_EQ(c.frames_delivered, 90);  // pass 1 only
  EXPECT_EQ(c.frames_lost, 10);       // of the 20 lost, pass 1's
  EXPECT_EQ(c.lost_revisit_frames, 0);  // pass 0 lost the same places: never seen
  EXPECT_DOUBLE_EQ(c.recall_all_frames, 1.0);
}

TEST(Coverage, JsonHasExactlyTheFiveFieldsAndNullForUndefined) {
  CoverageResult c;
  c.frames_delivered = 3;
  c.frames_lost = 2;
  c.lost_revisit_frames = 1;
  c.recall_all_frames = 0.5;
  c.loop_closure_recall_all_frames = std::nan("");
  const nlohmann::json j = ToJson(c);
  EXPECT_EQ(j, nlohmann::json::parse(R"({"frames_delivered": 3, "frames_lost": 2, "lost_revisit_frames": 1,
                                         "recall_all_frames": 0.5, "loop_closure_recall_all_frames": null})"));
  EvaluationResult r;
  EXPECT_FALSE(ToJson(r).contains("coverage"));  // only when scored
  r.coverage = c;
  EXPECT_EQ(ToJson(r)["coverage"], j);
}

}  // namespace
}  // namespace ratsim::scenarios
