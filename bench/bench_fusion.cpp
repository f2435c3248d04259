// Per-frame cost of the multi-sensor fusion (the fusion paper) against run length, for the paper's
// fixed-rate sensor-template learning and for novelty-only learning (its sec. 6.2).
//
// The robot drives laps of a loop of kPlaces places (a fixed-size environment) with the fusion
// paper's sensors (Kinect depth 108, laser 181, sonar 8, camera 108 values). Readings are seeded
// smooth random vectors along the loop with fresh seeded noise on every lap, so each lap revisits
// the same places. Experiences come from a perfect map (one per frame, at its place).
// Setup runs Fusion::Process over `frames` frames (built once per case and copied, not timed);
// the timed call is Process + LinkLearnt on the frames that follow. With fixed-rate learning
// every timed frame also adds a template per sensor, as a continuing run would, so the number
// of timed frames is fixed (kTimedFrames per repetition, each repetition from a fresh copy) to
// keep the growth small; the counters report the sizes after timing.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <utility>
#include <vector>

#include "ratslam/angles.h"
#include "ratslam/fusion.h"
#include "ratslam/params.h"

namespace {

using ratslam::Fusion;
using ratslam::FusionParams;
using ratslam::SensorReadings;

constexpr int kPlaces = 500;   // 50 m loop at 0.1 m per frame
constexpr int kKeySpacing = 10;
constexpr int kNoiseLaps = 4;  // noisy laps pre-generated, cycled
constexpr int kTimedFrames = 200;
using ratslam::kPi;

std::vector<std::vector<float>> LoopReadings(uint32_t seed, int length, float max_reading) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  const int keys = kPlaces / kKeySpacing;
  std::vector<std::vector<float>> key(keys, std::vector<float>(length));
  for (auto& k : key) {
    for (float& v : k) v = u(rng);
  }
  std::vector<std::vector<float>> out(kPlaces, std::vector<float>(length));
  for (int p = 0; p < kPlaces; ++p) {
    const int a = p / kKeySpacing, b = (a + 1) % keys;
    const float t = static_cast<float>(p % kKeySpacing) / kKeySpacing;
    for (int x = 0; x < length; ++x) out[p][x] = max_reading * ((1 - t) * key[a][x] + t * key[b][x]);
  }
  return out;
}

// kNoiseLaps laps of readings of every sensor, frame k = lap k / kPlaces, place k % kPlaces.
const std::vector<SensorReadings>& Frames() {
  static const std::vector<SensorReadings> frames = [] {
    const FusionParams p;
    std::vector<std::vector<std::vector<float>>> world;
    for (size_t i = 0; i < p.sensors.size(); ++i) {
      world.push_back(LoopReadings(100 + static_cast<uint32_t>(i), p.sensors[i].length,
                                   static_cast<float>(p.sensors[i].max_reading)));
    }
    std::mt19937 rng(20240602);
    std::uniform_real_distribution<float> noise(-0.01f, 0.01f);
    std::vector<SensorReadings> out;
    for (int k = 0; k < kNoiseLaps * kPlaces; ++k) {
      SensorReadings r;
      for (size_t i = 0; i < p.sensors.size(); ++i) {
        const float max_reading = static_cast<float>(p.sensors[i].max_reading);
        std::vector<float> v = world[i][k % kPlaces];
        for (float& x : v) x = std::clamp(x + max_reading * noise(rng), 0.f, max_reading);
        r[p.sensors[i].name] = std::move(v);
      }
      out.push_back(std::move(r));
    }
    return out;
  }();
  return frames;
}

bool Position(int64_t experience, double* x, double* y) {
  const double a = 2 * kPi * static_cast<double>(experience % kPlaces) / kPlaces;
  const double radius = kPlaces * 0.1 / (2 * kPi);
  *x = radius * std::cos(a);
  *y = radius * std::sin(a);
  return true;
}

void Step(Fusion& f) {
  const int64_t k = f.frames();
  const std::vector<SensorReadings>& frames = Frames();
  const ratslam::FusionResult r =
      f.Process(frames[k % frames.size()], [](int id, double* x, double* y) { return Position(id, x, y); });
  benchmark::DoNotOptimize(r.super_id);
  f.LinkLearnt(static_cast<int>(k));
}

const Fusion& Prepared(bool novelty, int frames) {
  static std::map<std::pair<bool, int>, std::unique_ptr<Fusion>> cache;
  auto& slot = cache[{novelty, frames}];
  if (!slot) {
    FusionParams p;
    p.enabled = true;
    p.novelty_learning = novelty;
    slot = std::make_unique<Fusion>(p);
    for (int k = 0; k < frames; ++k) Step(*slot);
  }
  return *slot;
}

void BM_FusionFrame(benchmark::State& state) {
  const bool novelty = state.range(0) != 0;
  const int frames = static_cast<int>(state.range(1));
  Fusion f = Prepared(novelty, frames);  // a copy: timing continues the run
  const int before = f.templates(1);
  for (auto _ : state) Step(f);
  double templates = 0;
  for (int i = 0; i < f.sensor_count(); ++i) templates += f.templates(i);
  state.counters["templates_per_sensor"] = templates / f.sensor_count();
  state.counters["templates_before"] = before;
  state.counters["super_templates"] = f.super_templates();
}

BENCHMARK(BM_FusionFrame)
    ->ArgNames({"novelty", "frames"})
    ->ArgsProduct({{0, 1}, {1000, 5000, 20000}})
    ->Iterations(kTimedFrames)
    ->Repetitions(3)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
