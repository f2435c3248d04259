#include "ratslam/fusion.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "ratslam/angles.h"
#include "ratslam/io/params_json.h"
#include "ratslam/pipeline.h"

namespace ratslam {
namespace {

constexpr int kPlaces = 200;         // places per lap
constexpr double kSpacing_m = 0.1;   // between neighbouring places
constexpr int kKeySpacing = 10;      // places between independent random readings

// Readings of one sensor at every place of a loop: independent random vectors every kKeySpacing
// places, linearly interpolated between, so readings change smoothly along the loop (about 0.033
// mean difference per place) and places more than kKeySpacing apart are unrelated (about 0.33).
std::vector<std::vector<float>> LoopReadings(unsigned seed, int length, float max_reading,
                                             int places = kPlaces) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  const int keys = places / kKeySpacing;
  std::vector<std::vector<float>> key(keys, std::vector<float>(length));
  for (auto& k : key) {
    for (float& v : k) v = u(rng);
  }
  std::vector<std::vector<float>> out(places, std::vector<float>(length));
  for (int p = 0; p < places; ++p) {
    const int a = p / kKeySpacing, b = (a + 1) % keys;
    const float t = static_cast<float>(p % kKeySpacing) / kKeySpacing;
    for (int x = 0; x < length; ++x) out[p][x] = max_reading * ((1 - t) * key[a][x] + t * key[b][x]);
  }
  return out;
}

// reading plus uniform noise of +-1 % of the maximum, clamped, seeded.
std::vector<float> Noisy(const std::vector<float>& reading, float max_reading, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-0.01f, 0.01f);
  std::vector<float> out = reading;
  for (float& v : out) v = std::clamp(v + max_reading * u(rng), 0.f, max_reading);
  return out;
}

FusionParams ThreeSensors() {
  FusionParams p;
  p.enabled = true;
  p.sensors = {{"laser", 181, 0.07, 8.0}, {"sonar", 8, 0.15, 5.0}, {"camera", 108, 0.15, 255.0}};
  return p;
}

struct Frame {
  SensorReadings readings;
  int place = 0;
};

// The loop world of the three sensors.
struct World {
  std::vector<std::vector<float>> laser = LoopReadings(11, 181, 8.f);
  std::vector<std::vector<float>> sonar = LoopReadings(12, 8, 5.f);
  std::vector<std::vector<float>> camera = LoopReadings(13, 108, 255.f);

  Frame At(int place, int lap) const {
    const unsigned s = static_cast<unsigned>(1000 * lap + place) * 3;
    Frame f;
    f.place = place;
    f.readings["laser"] = Noisy(laser[place], 8.f, s);
    f.readings["sonar"] = Noisy(sonar[place], 5.f, s + 1);
    f.readings["camera"] = Noisy(camera[place], 255.f, s + 2);
    return f;
  }
};

// Two laps; on the second the camera is dark (a constant reading).
std::vector<Frame> DarkSecondLap() {
  const World world;
  std::vector<Frame> frames;
  for (int lap = 0; lap < 2; ++lap) {
    for (int p = 0; p < kPlaces; ++p) {
      frames.push_back(world.At(p, lap));
      if (lap == 1) frames.back().readings["camera"] = std::vector<float>(108, 10.f);
    }
  }
  return frames;
}

// A perfect experience map for the bare Fusion: one experience per frame, at its place.
struct FakeMap {
  std::vector<int> place;  // of experience id = frame index
  ExperiencePosition Lookup() const {
    return [this](int id, double* x, double* y) {
      if (id < 0 || id >= static_cast<int>(place.size()) || place[id] < 0) return false;
      const double a = 2 * kPi * place[id] / kPlaces, radius = kPlaces * kSpacing_m / (2 * kPi);
      *x = radius * std::cos(a);
      *y = radius * std::sin(a);
      return true;
    };
  }
};

std::vector<FusionResult> RunFrames(Fusion& fusion, FakeMap& map, const std::vector<Frame>& frames) {
  std::vector<FusionResult> out;
  for (const Frame& f : frames) {
    out.push_back(fusion.Process(f.readings, map.Lookup()));
    fusion.LinkLearnt(static_cast<int>(map.place.size()));
    map.place.push_back(f.place);
  }
  return out;
}

int PlaceDistance(int a, int b) {
  const int d = std::abs(a - b) % kPlaces;
  return std::min(d, kPlaces - d);
}

// Share of frames [from, to) that recall a super template learnt on the first lap within 5
// places of where they are.
double LapOneRecall(const std::vector<int64_t>& super_frame, const std::vector<int>& super_ids,
                    const std::vector<int>& places, int from, int to) {
  int hits = 0;
  for (int k = from; k < to; ++k) {
    const int64_t learnt = super_frame[super_ids[k]];
    if (learnt < k && learnt < kPlaces && PlaceDistance(static_cast<int>(learnt), places[k]) <= 5) {
      ++hits;
    }
  }
  return static_cast<double>(hits) / (to - from);
}

double LapOneRecall(const Fusion& f, const std::vector<FusionResult>& results,
                    const std::vector<Frame>& frames, int from, int to) {
  std::vector<int64_t> super_frame;
  for (int i = 0; i < f.super_templates(); ++i) super_frame.push_back(f.super_frame(i));
  std::vector<int> ids, places;
  for (size_t k = 0; k < results.size(); ++k) {
    ids.push_back(results[k].super_id);
    places.push_back(frames[k].place);
  }
  return LapOneRecall(super_frame, ids, places, from, to);
}

std::string Error(const FusionParams& p) {
  try {
    Validate(p);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

std::string ProcessError(Fusion& f, const SensorReadings& r) {
  try {
    f.Process(r, {});
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Fusion, DefaultsAreFusionPaperTable1) {
  const FusionParams p;
  EXPECT_FALSE(p.enabled);
  EXPECT_TRUE(p.dynamic_weights);
  EXPECT_TRUE(p.expectation);
  EXPECT_FALSE(p.novelty_learning);
  EXPECT_EQ(p.learn_interval_frames, 1);
  EXPECT_EQ(p.k1, 0.95);
  EXPECT_EQ(p.k2, 0.95);
  EXPECT_EQ(p.k3, 0.95);
  EXPECT_EQ(p.super_threshold, 0.07);
  EXPECT_EQ(p.recency_frames, 50);
  EXPECT_EQ(p.dthresh_m, 0.5);
  EXPECT_EQ(p.srecall, 0.15);
  ASSERT_EQ(p.sensors.size(), 4u);
  const char* names[] = {"kinect", "laser", "sonar", "camera"};
  const double sthresh[] = {0.07, 0.07, 0.15, 0.15};
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(p.sensors[i].name, names[i]);
    EXPECT_EQ(p.sensors[i].sthresh, sthresh[i]) << names[i];
  }
  EXPECT_EQ(p.sensors[0].length, 108);
  EXPECT_EQ(p.sensors[3].length, 108);
  EXPECT_EQ(p.sensors[3].max_reading, 255.0);
  EXPECT_EQ(Error(p), "");
}

TEST(Fusion, RecognitionRateFollowsK1AndIgnoresYoungTemplates) {
  for (bool novelty : {false, true}) {
    FusionParams p;
    p.sensors = {{"s", 16, 0.1, 1.0}};
    p.k1 = 0.9;
    p.recency_frames = 10;
    p.novelty_learning = novelty;
    Fusion f(p);
    const SensorReadings same = {{"s", std::vector<float>(16, 0.5f)}};
    for (int t = 0; t < 30; ++t) {
      const SensorMatch m = f.Process(same, {}).sensors[0];
      if (t < 10) {
        // The reading equals a stored template from frame 1 on, but it is younger than sigma.
        EXPECT_EQ(m.template_id, -1) << t;
        EXPECT_FALSE(m.familiar) << t;
        EXPECT_EQ(m.recognition, 0.0) << t;
      } else {
        EXPECT_EQ(m.template_id, 0) << t << ": of equal templates the oldest";
        EXPECT_TRUE(m.familiar) << t;
        EXPECT_EQ(m.distance, 0.0);
        EXPECT_NEAR(m.recognition, 1 - std::pow(0.9, t - 9), 1e-12) << t;
      }
    }
    // A new reading: its template is young, so r decays by k1 per frame.
    const SensorReadings other = {{"s", std::vector<float>(16, 0.9f)}};
    double r = f.recognition()[0];
    for (int t = 0; t < 10; ++t) {
      const SensorMatch m = f.Process(other, {}).sensors[0];
      EXPECT_FALSE(m.familiar) << t;
      EXPECT_NEAR(m.recognition, 0.9 * r, 1e-12) << t;
      r = m.recognition;
    }
    EXPECT_EQ(f.templates(0), novelty ? 2 : 40) << "novelty learning keeps one per reading";
  }
}

TEST(Fusion, AgreeingSensorsKeepWeightOne) {
  const World world;
  std::vector<Frame> frames;
  for (int lap = 0; lap < 2; ++lap) {
    for (int p = 0; p < kPlaces; ++p) frames.push_back(world.At(p, lap));
  }
  Fusion f(ThreeSensors());
  FakeMap map;
  const std::vector<FusionResult> results = RunFrames(f, map, frames);
  double lowest = 1;
  int familiar_frames = 0;
  for (const FusionResult& r : results) {
    for (const SensorMatch& m : r.sensors) lowest = std::min(lowest, m.weight);
    familiar_frames += r.majority_familiar;
  }
  EXPECT_GT(lowest, 0.95);
  EXPECT_GT(familiar_frames, kPlaces * 0.8) << "the second lap is recognised by every sensor";
  EXPECT_FALSE(results[kPlaces - 1].majority_familiar) << "the first lap is all new";
  EXPECT_GT(LapOneRecall(f, results, frames, kPlaces, 2 * kPlaces), 0.9);
}

TEST(Fusion, SensorMatchingPlacesElsewhereIsDownWeighted) {
  const World world;
  std::vector<Frame> frames;
  for (int lap = 0; lap < 2; ++lap) {
    for (int p = 0; p < kPlaces; ++p) {
      frames.push_back(world.At(p, lap));
      // On lap 2 the camera reports what it saw half a lap away: confident, familiar and wrong.
      if (lap == 1) frames.back().readings["camera"] = world.At((p + kPlaces / 2) % kPlaces, 1).readings["camera"];
    }
  }
  Fusion f(ThreeSensors());
  FakeMap map;
  std::vector<FusionResult> results = RunFrames(f, map, frames);
  const FusionResult& end = results.back();
  EXPECT_TRUE(end.sensors[2].familiar) << "the camera does recognise, the wrong place";
  EXPECT_LT(end.sensors[2].weight, 0.1);
  EXPECT_GT(end.sensors[0].weight, 0.9);
  EXPECT_GT(end.sensors[1].weight, 0.9);
  EXPECT_LT(end.coherence[0 * 3 + 2], 0.05) << "laser-camera";
  EXPECT_GT(end.coherence[0 * 3 + 1], 0.9) << "laser-sonar";

  // Then nothing is familiar to any sensor (a new, never repeated stretch): all weights drift back
  // to 1 at the rate k3.
  const std::vector<std::vector<float>> laser = LoopReadings(21, 181, 8.f, 400);
  const std::vector<std::vector<float>> sonar = LoopReadings(22, 8, 5.f, 400);
  const std::vector<std::vector<float>> camera = LoopReadings(23, 108, 255.f, 400);
  double previous = end.sensors[2].weight;
  bool chi_ended = false;
  for (int p = 0; p < 150; ++p) {
    const FusionResult r = f.Process({{"laser", laser[p]}, {"sonar", sonar[p]}, {"camera", camera[p]}},
                                     map.Lookup());
    f.LinkLearnt(static_cast<int>(map.place.size()));
    map.place.push_back(-1000);  // nowhere near the loop
    if (!r.majority_familiar) chi_ended = true;
    if (chi_ended) {
      EXPECT_FALSE(r.majority_familiar) << p;
      EXPECT_GE(r.sensors[2].weight, previous) << p;
      EXPECT_NEAR(1 - r.sensors[2].weight, 0.95 * (1 - previous), 1e-12) << p;
    }
    previous = r.sensors[2].weight;
  }
  EXPECT_TRUE(chi_ended);
  for (double w : f.weights()) EXPECT_GT(w, 0.9);
}

TEST(Fusion, ZeroWeightSensorCanNeitherCauseNorVetoAMatch) {
  FusionParams p;
  p.sensors = {{"a", 4, 0.1, 1.0}, {"b", 2, 0.1, 1.0}};
  Fusion f(p);
  const SensorReadings stored = {{"a", {0, 0, 0, 0}}, {"b", {0, 0}}};
  EXPECT_EQ(f.MatchSuper(stored, {1, 1}).id, -1) << "no super templates yet";
  EXPECT_TRUE(f.Process(stored, {}).super_learnt);
  const SensorReadings a_same = {{"a", {0, 0, 0, 0}}, {"b", {1, 1}}};
  const SensorReadings b_same = {{"a", {1, 1, 1, 1}}, {"b", {0, 0}}};
  // b cannot veto a's match, nor make one of its own.
  EXPECT_EQ(f.MatchSuper(a_same, {1, 0}).distance, 0.0);
  EXPECT_EQ(f.MatchSuper(b_same, {1, 0}).distance, 1.0);
  EXPECT_EQ(f.MatchSuper(b_same, {0, 1}).distance, 0.0);
  // Weighted mean over elements: (w_a * 4 * |da| + w_b * 2 * |db|) / (4 w_a + 2 w_b).
  EXPECT_NEAR(f.MatchSuper(a_same, {1, 1}).distance, 2.0 / 6.0, 1e-12);
  EXPECT_NEAR(f.MatchSuper(a_same, {1, 0.5}).distance, 1.0 / 5.0, 1e-12);
  EXPECT_NEAR(f.MatchSuper(b_same, {0.25, 1}).distance, 1.0 / 3.0, 1e-12);
  // Only relative weights matter.
  EXPECT_NEAR(f.MatchSuper(a_same, {0.1, 0.05}).distance, 1.0 / 5.0, 1e-12);
  EXPECT_THROW(f.MatchSuper(a_same, {0, 0}), std::invalid_argument);
  EXPECT_THROW(f.MatchSuper(a_same, {1}), std::invalid_argument);
  EXPECT_THROW(f.MatchSuper(a_same, {1, -1}), std::invalid_argument);
}

TEST(Fusion, SuperTemplatesRecallTheNearestWithinS) {
  FusionParams p;
  p.sensors = {{"a", 10, 0.1, 1.0}};
  Fusion f(p);
  const FusionResult first = f.Process({{"a", std::vector<float>(10, 0.2f)}}, {});
  EXPECT_TRUE(first.super_learnt);
  EXPECT_EQ(first.super_id, 0);
  EXPECT_TRUE(std::isnan(first.super_distance));
  const FusionResult far = f.Process({{"a", std::vector<float>(10, 0.6f)}}, {});
  EXPECT_TRUE(far.super_learnt);
  EXPECT_EQ(far.super_id, 1);
  EXPECT_EQ(far.super_best_id, 0);
  EXPECT_NEAR(far.super_distance, std::lround(0.4 * 255) / 255.0, 1e-12);
  const FusionResult near = f.Process({{"a", std::vector<float>(10, 0.25f)}}, {});
  EXPECT_FALSE(near.super_learnt);
  EXPECT_EQ(near.super_id, 0);
  EXPECT_LE(near.super_distance, p.super_threshold);
  EXPECT_EQ(f.super_templates(), 2);
}

// The paper's experiment in small: lights out on the second lap. Weighting recognises the
// second lap through the range sensors; without it the dark camera vetoes every match.
class DarkCamera : public ::testing::TestWithParam<bool> {};

TEST_P(DarkCamera, WeightingRecognisesTheDarkLapUnweightedDoesNot) {
  const std::vector<Frame> frames = DarkSecondLap();
  FusionParams weighted = ThreeSensors();
  weighted.novelty_learning = GetParam();
  FusionParams unweighted = weighted;
  unweighted.dynamic_weights = false;

  Fusion fw(weighted), fu(unweighted);
  FakeMap mw, mu;
  const std::vector<FusionResult> rw = RunFrames(fw, mw, frames);
  const std::vector<FusionResult> ru = RunFrames(fu, mu, frames);

  for (const FusionResult& r : ru) {
    for (const SensorMatch& m : r.sensors) ASSERT_EQ(m.weight, 1.0) << "unweighted keeps weights 1";
  }
  const double weighted_recall = LapOneRecall(fw, rw, frames, kPlaces + kPlaces / 2, 2 * kPlaces);
  const double unweighted_recall = LapOneRecall(fu, ru, frames, kPlaces, 2 * kPlaces);
  EXPECT_GT(weighted_recall, 0.9);
  EXPECT_LT(unweighted_recall, 0.05);
  // Range sensors trusted, the camera not, once the dark lap is under way.
  const FusionResult& end = rw.back();
  EXPECT_GT(end.sensors[0].weight, 0.9);
  EXPECT_GT(end.sensors[1].weight, 0.9);
  EXPECT_LT(end.sensors[2].weight, 0.1);
  // Lap 1 taught both the same super templates.
  EXPECT_EQ(rw[kPlaces - 1].super_id, ru[kPlaces - 1].super_id);
  EXPECT_LT(fw.super_templates(), fu.super_templates());
}

std::string LearningName(const ::testing::TestParamInfo<bool>& param) {
  return param.param ? "Novelty" : "FixedRate";
}

INSTANTIATE_TEST_SUITE_P(Learning, DarkCamera, ::testing::Values(false, true), LearningName);

TEST(Fusion, NoveltyLearningGrowsWithTheEnvironmentNotTheRun) {
  const World world;
  FusionParams fixed = ThreeSensors();
  FusionParams novelty = fixed;
  novelty.novelty_learning = true;
  Fusion ff(fixed), fn(novelty);
  FakeMap mf, mn;
  std::vector<int> after_lap_one(3);
  std::vector<Frame> frames;
  for (int lap = 0; lap < 5; ++lap) {
    frames.clear();
    for (int p = 0; p < kPlaces; ++p) frames.push_back(world.At(p, lap));
    RunFrames(ff, mf, frames);
    RunFrames(fn, mn, frames);
    if (lap == 0) {
      for (int i = 0; i < 3; ++i) after_lap_one[i] = fn.templates(i);
    }
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(ff.templates(i), 5 * kPlaces);
    EXPECT_LT(fn.templates(i), kPlaces) << i;
    EXPECT_LE(fn.templates(i), after_lap_one[i] * 1.25) << i << ": laps 2-5 add little";
    EXPECT_EQ(fn.template_frame(i, 0), 0);
  }
  // Weights stay 1 in both: all sensors agree.
  for (double w : fn.weights()) EXPECT_GT(w, 0.95);
}

TEST(Fusion, CrossIndexRecordsWhatEachSensorSawWhenATemplateWasLearnt) {
  // Sensor a changes every frame, b only every third frame: with novelty learning b learns a
  // third as often, and each of a's templates points at the b template of its moment.
  FusionParams p;
  p.sensors = {{"a", 8, 0.05, 1.0}, {"b", 8, 0.05, 1.0}};
  p.novelty_learning = true;
  p.expectation = true;
  Fusion f(p);
  for (int t = 0; t < 9; ++t) {
    const FusionResult r =
        f.Process({{"a", std::vector<float>(8, 0.1f * t)}, {"b", std::vector<float>(8, 0.3f * (t / 3))}}, {});
    EXPECT_EQ(r.sensors[0].learnt_id, t);
    EXPECT_EQ(r.sensors[1].learnt_id, t % 3 == 0 ? t / 3 : -1);
    f.LinkLearnt(t);
  }
  EXPECT_EQ(f.templates(0), 9);
  EXPECT_EQ(f.templates(1), 3);
  for (int t = 0; t < 9; ++t) {
    EXPECT_EQ(f.cross_index(0, t, 0), t);
    EXPECT_EQ(f.cross_index(0, t, 1), t / 3) << t;
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(f.cross_index(1, k, 0), 3 * k);
    EXPECT_EQ(f.cross_index(1, k, 1), k);
  }
  EXPECT_EQ(f.template_experience(0, 4), 4);
  EXPECT_EQ(f.template_experience(1, 2), 6);
}

TEST(Fusion, ExpectationRejectsASensorThatOnlyKnowsTheNewConditions) {
  // Camera templates of lap 1 (lit) and a dark camera that after sigma frames recognises its own
  // dark templates at the right places (a camera that has learnt the dark): spatially coherent
  // with the laser, but the laser's lap-1 match expects a lit camera template. With expectation
  // the camera stays down-weighted; without, it regains trust.
  // On lap 3 the range sensors repeat lap 1 exactly, so they match lap-1 templates.
  const World world;
  const std::vector<std::vector<float>> dark = LoopReadings(31, 108, 40.f);
  std::vector<Frame> frames;
  for (int lap = 0; lap < 3; ++lap) {
    for (int p = 0; p < kPlaces; ++p) {
      frames.push_back(world.At(p, lap == 2 ? 0 : lap));
      if (lap > 0) frames.back().readings["camera"] = Noisy(dark[p], 40.f, 7 * p + lap);
    }
  }
  double camera_weight[2];
  for (bool expectation : {true, false}) {
    FusionParams p = ThreeSensors();
    p.expectation = expectation;
    Fusion f(p);
    FakeMap map;
    const std::vector<FusionResult> r = RunFrames(f, map, frames);
    camera_weight[expectation] = r.back().sensors[2].weight;
  }
  EXPECT_LT(camera_weight[true], 0.1);
  EXPECT_GT(camera_weight[false], 0.9);
}

TEST(Fusion, BadParamsAreRejectedNamingTheField) {
  struct Case {
    void (*change)(FusionParams*);
    const char* expected;
  };
  const Case cases[] = {
      {[](FusionParams* p) { p->k1 = 1.5; }, "fusion.k1 must be in [0, 1]"},
      {[](FusionParams* p) { p->k3 = -0.1; }, "fusion.k3"},
      {[](FusionParams* p) { p->k2 = std::numeric_limits<double>::quiet_NaN(); }, "fusion.k2"},
      {[](FusionParams* p) { p->super_threshold = 0; }, "fusion.super_threshold"},
      {[](FusionParams* p) { p->recency_frames = -1; }, "fusion.recency_frames"},
      {[](FusionParams* p) { p->learn_interval_frames = 0; }, "fusion.learn_interval_frames"},
      {[](FusionParams* p) { p->dthresh_m = 0; }, "fusion.dthresh_m"},
      {[](FusionParams* p) { p->srecall = 2; }, "fusion.srecall"},
      {[](FusionParams* p) { p->sensors.clear(); }, "fusion.sensors must list at least one sensor"},
      {[](FusionParams* p) { p->sensors[1].name = "kinect"; }, "fusion.sensors.1.name repeats"},
      {[](FusionParams* p) { p->sensors[0].name = ""; }, "fusion.sensors.0.name must not be empty"},
      {[](FusionParams* p) { p->sensors[0].name = "a.b"; }, "fusion.sensors.0.name"},
      {[](FusionParams* p) { p->sensors[0].name = "12"; }, "fusion.sensors.0.name must not be a number"},
      {[](FusionParams* p) { p->sensors[2].length = 0; }, "fusion.sensors.2.length must be in [1, 1048576], got 0 (sensor 'sonar')"},
      {[](FusionParams* p) { p->sensors[3].sthresh = 0; }, "fusion.sensors.3.sthresh"},
      {[](FusionParams* p) { p->sensors[1].max_reading = -8; }, "fusion.sensors.1.max_reading must be > 0"},
  };
  for (const Case& c : cases) {
    FusionParams p;
    p.enabled = true;
    c.change(&p);
    const std::string e = Error(p);
    EXPECT_NE(e.find(c.expected), std::string::npos) << "'" << e << "' lacks '" << c.expected << "'";
    EXPECT_THROW(Fusion{p}, std::invalid_argument) << c.expected;
    PipelineParams pp;
    pp.fusion = p;
    EXPECT_THROW(Pipeline{pp}, std::invalid_argument) << c.expected;
  }
}

TEST(Fusion, BadReadingsAreRejectedNamingTheSensor) {
  Fusion f(ThreeSensors());
  const Frame good = World().At(0, 0);
  SensorReadings r = good.readings;
  r["laser"].pop_back();
  EXPECT_EQ(ProcessError(f, r), "fusion: sensor 'laser' gave 180 values, expected 181");
  r = good.readings;
  r.erase("sonar");
  EXPECT_EQ(ProcessError(f, r), "fusion: no reading for sensor 'sonar'");
  r = good.readings;
  r["lidar"] = {1.f};
  EXPECT_EQ(ProcessError(f, r), "fusion: reading for unknown sensor 'lidar' (not in fusion.sensors)");
  r = good.readings;
  r["camera"][7] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(ProcessError(f, r), "fusion: sensor 'camera' value 7 is not finite");
  EXPECT_EQ(f.frames(), 0) << "a rejected frame changes nothing";
  EXPECT_EQ(ProcessError(f, good.readings), "");
}

TEST(Fusion, OverridesAndJsonReachEveryField) {
  PipelineParams p;
  ApplyOverride("fusion.k1=0.9", &p);
  EXPECT_EQ(p.fusion.k1, 0.9);
  ApplyOverride("fusion.enabled=true", &p);
  ApplyOverride("fusion.sensors.laser.sthresh=0.1", &p);
  EXPECT_EQ(p.fusion.sensors[1].sthresh, 0.1);
  ApplyOverride("fusion.sensors.2.length=16", &p);
  EXPECT_EQ(p.fusion.sensors[2].length, 16);
  ApplyOverride(R"(fusion.sensors=[{"name":"lidar","length":360,"sthresh":0.05,"max_reading":30}])", &p);
  ASSERT_EQ(p.fusion.sensors.size(), 1u);
  EXPECT_EQ(p.fusion.sensors[0].name, "lidar");
  EXPECT_EQ(p.fusion.sensors[0].max_reading, 30.0);
  const PipelineParams before = p;
  auto message = [&](const std::string& assignment) {
    try {
      ApplyOverride(assignment, &p);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("fusion.k2=2").find("fusion.k2 must be in [0, 1]"), std::string::npos);
  EXPECT_NE(message("fusion.sensors.radar.sthresh=0.1").find("fusion.sensors.radar names no element"),
            std::string::npos);
  EXPECT_NE(message("fusion.sensors.3.sthresh=0.1").find("fusion.sensors.3"), std::string::npos);
  EXPECT_NE(message("fusion.sensors.0.range=3").find("fusion.sensors.0.range is not a known parameter"),
            std::string::npos);
  EXPECT_NE(message("fusion.sensors=[{\"name\":\"x\"}]").find("fusion.sensors.0.length"), std::string::npos);
  EXPECT_NE(message("fusion.sensors=3").find("fusion.sensors must be a string"), std::string::npos);
  EXPECT_NE(message("fusion.sensors=[]").find("at least one sensor"), std::string::npos);
  EXPECT_NE(message("fusion.sensors=").find("at least one sensor"), std::string::npos);
  EXPECT_NE(message("fusion.sensors=a:1:0.1").find("fusion.sensors sensor 0 'a:1:0.1' is not name:length"),
            std::string::npos);
  EXPECT_NE(message("fusion.sensors=a:1:0.1:1,b:x:0.1:1").find("sensor 1 'b:x:0.1:1': length"),
            std::string::npos);
  EXPECT_NE(message("fusion.sensors=a b:1:0.1:1").find("may hold only letters"), std::string::npos);
  EXPECT_EQ(ToJson(p), ToJson(before)) << "rejected overrides leave the parameters untouched";

  // JSON round trip and the text listing.
  PipelineParams q;
  q.fusion.novelty_learning = true;
  q.fusion.sensors[3].sthresh = 0.2;
  PipelineParams loaded;
  ApplyJson(nlohmann::json::parse(ToJson(q).dump()), &loaded, "test");
  EXPECT_EQ(ToJson(loaded), ToJson(q));
  EXPECT_EQ(loaded.fusion.sensors[3].sthresh, 0.2);
  EXPECT_EQ(ToJson(q).at("fusion").at("sensors"),
            "kinect:108:0.07:4.5,laser:181:0.07:8,sonar:8:0.15:5,camera:108:0.2:255");
  const std::string text = ToText(q);
  EXPECT_NE(text.find("fusion.k1 = 0.95"), std::string::npos) << text;
  EXPECT_NE(text.find("fusion.sensors = kinect:108:0.07:4.5,laser:181"), std::string::npos) << text;
  // The one-string form: a whole list in one --set, numbers read back exactly.
  ApplyOverride("fusion.sensors=lidar:360:0.05:30, sonar_ring:16:0.1234567890123:5.5", &q);
  ASSERT_EQ(q.fusion.sensors.size(), 2u);
  EXPECT_EQ(q.fusion.sensors[1].name, "sonar_ring");
  EXPECT_EQ(q.fusion.sensors[1].sthresh, 0.1234567890123);
  EXPECT_EQ(ParseSensors(FormatSensors(q.fusion.sensors))[1].sthresh, 0.1234567890123);
  q.fusion.sensors[0].max_reading = 1.0 / 3.0;
  EXPECT_EQ(ParseSensors(FormatSensors(q.fusion.sensors))[0].max_reading, 1.0 / 3.0);
  q.fusion.enabled = false;
  q.fusion.sensors.clear();
  EXPECT_NE(ToText(q).find("fusion.sensors =  "), std::string::npos);
  EXPECT_TRUE(ParseSensors(" ").empty());
}

TEST(Fusion, SaveLoadContinuesBitIdentically) {
  const std::vector<Frame> frames = DarkSecondLap();
  for (bool novelty : {false, true}) {
    FusionParams p = ThreeSensors();
    p.novelty_learning = novelty;
    Fusion whole(p);
    FakeMap map_whole;
    const std::vector<FusionResult> expected = RunFrames(whole, map_whole, frames);

    Fusion first(p);
    FakeMap map;
    const int split = kPlaces + 37;
    RunFrames(first, map, std::vector<Frame>(frames.begin(), frames.begin() + split));
    std::ostringstream out;
    BinaryWriter w(out);
    first.Save(w);
    std::istringstream in(out.str());
    BinaryReader r(in);
    Fusion resumed(p);
    resumed.Load(r);
    const std::vector<FusionResult> rest =
        RunFrames(resumed, map, std::vector<Frame>(frames.begin() + split, frames.end()));
    for (size_t k = 0; k < rest.size(); ++k) {
      const FusionResult& a = rest[k];
      const FusionResult& b = expected[split + k];
      ASSERT_EQ(a.super_id, b.super_id) << k;
      ASSERT_EQ(a.coherence, b.coherence) << k;
      for (int i = 0; i < 3; ++i) {
        ASSERT_EQ(a.sensors[i].weight, b.sensors[i].weight) << k;
        ASSERT_EQ(a.sensors[i].recognition, b.sensors[i].recognition) << k;
        ASSERT_EQ(a.sensors[i].template_id, b.sensors[i].template_id) << k;
      }
    }
    std::ostringstream a, b;
    BinaryWriter wa(a), wb(b);
    resumed.Save(wa);
    whole.Save(wb);
    EXPECT_EQ(a.str(), b.str());
  }
}

// --- Through the pipeline: super templates are the local view cells. ---

PipelineParams FusedPipeline(bool weighted) {
  PipelineParams p = AerialPreset();
  p.fusion = ThreeSensors();
  p.fusion.dynamic_weights = weighted;
  return p;
}

FrameInput Input(const Frame& f) {
  FrameInput in;
  in.sensors = f.readings;
  in.odometry = Odometry{kSpacing_m, 2 * kPi / kPlaces};  // around the loop, exactly
  return in;
}

TEST(FusionPipeline, SuperTemplatesDriveTheMapAndWeightingClosesTheDarkLap) {
  const std::vector<Frame> frames = DarkSecondLap();
  double recall[2];
  for (bool weighted : {false, true}) {
    Pipeline p(FusedPipeline(weighted));
    std::vector<int64_t> super_frame;
    std::vector<int> ids, places;
    for (size_t k = 0; k < frames.size(); ++k) {
      const FrameResult r = p.Process(Input(frames[k]));
      ASSERT_EQ(r.view.id, r.fusion.super_id);
      ASSERT_EQ(r.view.learnt, r.fusion.super_learnt);
      ASSERT_EQ(r.templates, p.fusion().super_templates());
      ASSERT_EQ(static_cast<int>(p.view_cells().size()), r.templates);
      ASSERT_EQ(p.experience_map().size(), r.experiences);
      if (r.view.learnt) super_frame.push_back(static_cast<int64_t>(k));
      ids.push_back(r.view.id);
      places.push_back(frames[k].place);
      EXPECT_FALSE(r.vo_valid);
      EXPECT_TRUE(r.external_odometry);
    }
    EXPECT_EQ(p.templates().size(), 0) << "no visual templates with fusion";
    // Every sensor template is linked to an experience of the map.
    for (int i = 0; i < 3; ++i) {
      for (int t = 0; t < p.fusion().templates(i); ++t) {
        const int e = p.fusion().template_experience(i, t);
        ASSERT_GE(e, 0);
        ASSERT_LT(e, p.experience_map().size());
      }
    }
    recall[weighted] = LapOneRecall(super_frame, ids, places, kPlaces + kPlaces / 2, 2 * kPlaces);
  }
  EXPECT_GT(recall[true], 0.9);
  EXPECT_LT(recall[false], 0.05);
}

TEST(FusionPipeline, SaveLoadContinuesBitIdentically) {
  const std::vector<Frame> frames = DarkSecondLap();
  for (bool novelty : {false, true}) {
    PipelineParams params = FusedPipeline(true);
    params.fusion.novelty_learning = novelty;
    Pipeline whole(params);
    std::vector<FrameResult> expected;
    for (const Frame& f : frames) expected.push_back(whole.Process(Input(f)));
    Pipeline first(params);
    const size_t split = kPlaces + 61;
    for (size_t k = 0; k < split; ++k) first.Process(Input(frames[k]));
    std::ostringstream out;
    first.Save(out);
    std::istringstream in(out.str());
    Pipeline resumed = Pipeline::Load(in);
    EXPECT_TRUE(resumed.params().fusion.enabled);
    EXPECT_EQ(resumed.params().fusion.novelty_learning, novelty);
    std::ostringstream again;
    resumed.Save(again);
    EXPECT_EQ(again.str(), out.str());
    for (size_t k = split; k < frames.size(); ++k) {
      const FrameResult r = resumed.Process(Input(frames[k]));
      ASSERT_EQ(r.view.id, expected[k].view.id) << k;
      ASSERT_EQ(r.experience_id, expected[k].experience_id) << k;
      ASSERT_EQ(r.map_x_m, expected[k].map_x_m) << k;
      ASSERT_EQ(r.fusion.sensors[2].weight, expected[k].fusion.sensors[2].weight) << k;
    }
    std::ostringstream a, b;
    resumed.Save(a);
    whole.Save(b);
    EXPECT_EQ(a.str(), b.str());
    // A damaged fusion section is refused.
    std::string damaged = out.str();
    const size_t at = damaged.find("FUSION\n");
    ASSERT_NE(at, std::string::npos);
    damaged[at + 7] ^= 0x01;  // the sensor count
    std::istringstream bad(damaged);
    EXPECT_THROW(Pipeline::Load(bad), std::runtime_error);
  }
}

TEST(FusionPipeline, NeedsAnImageOrOdometry) {
  Pipeline p(FusedPipeline(true));
  FrameInput in = Input(World().At(0, 0));
  in.odometry.reset();
  EXPECT_THROW(p.Process(in), std::invalid_argument);
  in.image = cv::Mat(200, 240, CV_8U, cv::Scalar(90));
  EXPECT_NO_THROW(p.Process(in));  // visual odometry on the image
}

TEST(FusionPipeline, SensorReadingsAreIgnoredWithoutFusion) {
  cv::Mat image(200, 240, CV_8U);
  cv::randu(image, 0, 255);
  Pipeline plain(AerialPreset()), with_sensors(AerialPreset());
  for (int k = 0; k < 5; ++k) {
    FrameInput in;
    in.image = image;
    const FrameResult a = plain.Process(in);
    in.sensors = World().At(k, 0).readings;
    const FrameResult b = with_sensors.Process(in);
    EXPECT_EQ(a.view.id, b.view.id);
    EXPECT_TRUE(b.fusion.sensors.empty());
  }
  std::ostringstream a, b;
  plain.Save(a);
  with_sensors.Save(b);
  EXPECT_EQ(a.str(), b.str());
}

// --- Reading helpers ---

TEST(FusionReadings, ImageBecomesTwelveByNineGrey) {
  cv::Mat bgr(90, 120, CV_8UC3, cv::Scalar(0, 0, 0));
  bgr(cv::Rect(60, 0, 60, 90)).setTo(cv::Scalar(255, 255, 255));
  const std::vector<float> v = ImageReading(bgr);
  ASSERT_EQ(v.size(), 108u);
  for (int y = 0; y < 9; ++y) {
    for (int x = 0; x < 12; ++x) EXPECT_EQ(v[y * 12 + x], x < 6 ? 0.f : 255.f) << x << "," << y;
  }
  EXPECT_EQ(ImageReading(cv::Mat(9, 12, CV_8U, cv::Scalar(77)), 4, 3), std::vector<float>(12, 77.f));
  EXPECT_THROW(ImageReading(cv::Mat()), std::invalid_argument);
  EXPECT_THROW(ImageReading(cv::Mat(9, 12, CV_32F)), std::invalid_argument);
}

TEST(FusionReadings, InvalidDepthReadsAsMaximumRange) {
  cv::Mat depth(90, 120, CV_32F, cv::Scalar(2.0f));
  depth(cv::Rect(0, 0, 10, 10)).setTo(0.0f);  // no return: the first cell
  depth(cv::Rect(10, 0, 10, 10)).setTo(std::numeric_limits<float>::quiet_NaN());
  depth(cv::Rect(20, 0, 10, 10)).setTo(9.0f);  // beyond the range
  depth(cv::Rect(30, 0, 5, 10)).setTo(0.0f);   // half a cell of holes: (2 + 4.5) / 2
  const std::vector<float> v = DepthReading(depth, 4.5);
  ASSERT_EQ(v.size(), 108u);
  EXPECT_FLOAT_EQ(v[0], 4.5f);
  EXPECT_FLOAT_EQ(v[1], 4.5f);
  EXPECT_FLOAT_EQ(v[2], 4.5f);
  EXPECT_FLOAT_EQ(v[3], 3.25f);
  EXPECT_FLOAT_EQ(v[50], 2.0f);
  cv::Mat depth64;
  depth.convertTo(depth64, CV_64F);
  EXPECT_EQ(DepthReading(depth64, 4.5), v);
  EXPECT_THROW(DepthReading(depth, 0), std::invalid_argument);
  EXPECT_THROW(DepthReading(cv::Mat(9, 12, CV_8U), 4.5), std::invalid_argument);
  const SensorSpec kinect = PioneerLabSensors()[0];
  const std::vector<float> n = NormalisedReading(v, kinect);
  EXPECT_EQ(n[0], 1.f);
  EXPECT_FLOAT_EQ(n[50], std::lround(255 * 2.0 / 4.5) / 255.f);
}

TEST(FusionReadings, RangeScanMissesReadAsMaximumRange) {
  const std::vector<float> v = RangeReading({1.0, 9.0, -0.5, std::numeric_limits<double>::infinity(), 3.0},
                                            8.0, {0, 0, 0, 0, 1});
  EXPECT_EQ(v, (std::vector<float>{1.f, 8.f, 0.f, 8.f, 8.f}));
  EXPECT_THROW(RangeReading({1.0, 2.0}, 8.0, {0}), std::invalid_argument);
  EXPECT_THROW(RangeReading({1.0}, -1.0), std::invalid_argument);
  const SensorSpec laser{"laser", 5, 0.07, 8.0};
  EXPECT_EQ(NormalisedReading(v, laser), (std::vector<float>{32 / 255.f, 1.f, 0.f, 1.f, 1.f}));
}

}  // namespace
}  // namespace ratslam
