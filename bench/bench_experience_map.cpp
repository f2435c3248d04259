// Experience-map relaxation: Relax(10) on a chain of N experiences with loop closures.
//
// The chain follows noisy odometry (1 m steps, slow random turns); every 25th step the walk
// closes a loop to a random earlier experience and continues from there, so there are about
// N / 25 extra links. Counter time_per_link_loop = time per Relax call / (links x loops).
// BM_ExperienceMapRelax has the bitwise fixed-point test alone (settle_tolerance 0);
// BM_ExperienceMapRelaxSettleCheck also runs the tolerance test of every pass (settle_tolerance
// 1e-300, which never settles these maps, so every pass still runs: the check's own cost). The
// default 1e-9 settles the map and then runs no pass at all, which is its point, not a cost per pass.
// Both run every pass whole (max_link_updates 0). BM_ExperienceMapRelaxBudget is a frame of the
// road preset (Relax(20)) at the default link budget on maps of 10,000 and 40,000 experiences:
// its time per call is the bound on a frame's relaxation, and stays flat as the map grows.
#include <benchmark/benchmark.h>

#include <random>
#include <type_traits>

#include "ratslam/experience_map.h"
#include "ratslam/params.h"

namespace {

constexpr int kLoops = 10;

// The baseline build (docs/benchmarks.md) predates these fields: set them where they exist.
template <class P, class = void>
struct HasBudget : std::false_type {};
template <class P>
struct HasBudget<P, std::void_t<decltype(P::max_link_updates), decltype(P::settle_tolerance)>>
    : std::true_type {};
template <class P>
void SetRelaxation(P* params, double settle_tolerance, bool whole_passes) {
  if constexpr (HasBudget<P>::value) {
    params->settle_tolerance = settle_tolerance;
    if (whole_passes) params->max_link_updates = 0;
  }
}

ratslam::ExperienceMap Build(int n, double settle_tolerance, bool whole_passes = true,
                             ratslam::ExperienceMapParams params = ratslam::AerialPreset().experience_map) {
  SetRelaxation(&params, settle_tolerance, whole_passes);
  ratslam::ExperienceMap map(params);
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

void RelaxLoop(benchmark::State& state, double settle_tolerance) {
  ratslam::ExperienceMap map = Build(static_cast<int>(state.range(0)), settle_tolerance);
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

void BM_ExperienceMapRelax(benchmark::State& state) { RelaxLoop(state, 0.0); }
void BM_ExperienceMapRelaxSettleCheck(benchmark::State& state) { RelaxLoop(state, 1e-300); }

void BM_ExperienceMapRelaxBudget(benchmark::State& state) {
  const ratslam::ExperienceMapParams road = ratslam::RoadPreset().experience_map;
  // Tolerance 1e-300: these maps never settle, so every call spends its whole budget.
  ratslam::ExperienceMap map = Build(static_cast<int>(state.range(0)), 1e-300, false, road);
  for (auto _ : state) {
    map.Relax(road.loops);
    benchmark::ClobberMemory();
  }
  state.counters["links"] = static_cast<double>(map.links().size());
}

BENCHMARK(BM_ExperienceMapRelax)
    ->ArgName("experiences")
    ->Arg(1000)
    ->Arg(5000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ExperienceMapRelaxSettleCheck)
    ->ArgName("experiences")
    ->Arg(1000)
    ->Arg(5000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ExperienceMapRelaxBudget)
    ->ArgName("experiences")
    ->Arg(10000)
    ->Arg(40000)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
