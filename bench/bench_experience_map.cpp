// Experience-map relaxation: Relax(10) on a chain of N experiences with loop closures.
//
// The chain follows noisy odometry (1 m steps, slow random turns); every 25th step the walk
// closes a loop to a random earlier experience and continues from there, so there are about
// N / 25 extra links. Counter time_per_link_loop = time per Relax call / (links x loops).
#include <benchmark/benchmark.h>

#include <random>

#include "ratslam/experience_map.h"
#include "ratslam/params.h"

namespace {

constexpr int kLoops = 10;

ratslam::ExperienceMap Build(int n) {
  ratslam::ExperienceMap map(ratslam::AerialPreset().experience_map);
  std::mt19937 rng(7);
  std::normal_distribution<double> turn(0.0, 0.3);
  map.Create({}, 0);
  for (int i = 1; i < n; ++i) {
    map.Integrate(1.0, turn(rng));
    map.Create({}, i);
    if (i % 25 == 0) {
      map.Integrate(0.5, turn(rng));
      map.MoveTo(std::uniform_int_distribution<int>(0, i - 2)(rng));
    }
  }
  return map;
}

void BM_ExperienceMapRelax(benchmark::State& state) {
  ratslam::ExperienceMap map = Build(static_cast<int>(state.range(0)));
  map.Relax(50);  // settle the worst of the loop-closure error first
  for (auto _ : state) {
    map.Relax(kLoops);
    benchmark::ClobberMemory();
  }
  const double links = static_cast<double>(map.links().size());
  state.counters["links"] = links;
  state.counters["time_per_link_loop"] =
      benchmark::Counter(links * kLoops, benchmark::Counter::kIsIterationInvariantRate |
                                             benchmark::Counter::kInvert);
}

BENCHMARK(BM_ExperienceMapRelax)
    ->ArgName("experiences")
    ->Arg(1000)
    ->Arg(5000)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
