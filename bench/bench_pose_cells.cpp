// Pose cell attractor: Step() and Step() + PathIntegrate() with a typical moving packet.
//
// The network starts from its single-cell injection at the centre and runs 40 warm-up frames of
// Step() + PathIntegrate(0.4 m, 0.05 rad), so the packet has spread to its working shape. Timing
// continues the same motion (the state keeps evolving like a real run).
#include <benchmark/benchmark.h>

#include "ratslam/params.h"
#include "ratslam/pose_cells.h"

namespace {

constexpr double kTranslationM = 0.4, kRotationRad = 0.05;

ratslam::PoseCellNetwork Warm(int dim_xy) {
  ratslam::PoseCellParams p = ratslam::AerialPreset().pose_cells;
  p.dim_xy = dim_xy;  // dim_th stays 36
  ratslam::PoseCellNetwork pc(p);
  for (int i = 0; i < 40; ++i) {
    pc.Step();
    pc.PathIntegrate(kTranslationM, kRotationRad);
  }
  return pc;
}

void Counters(benchmark::State& state, const ratslam::PoseCellNetwork& pc) {
  int active = 0;
  for (double v : pc.activity()) active += v > 0;
  state.counters["active_cells"] = active;
  state.counters["cells"] = static_cast<double>(pc.activity().size());
}

void BM_PoseCellStep(benchmark::State& state) {
  ratslam::PoseCellNetwork pc = Warm(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    pc.Step();
    benchmark::ClobberMemory();
  }
  Counters(state, pc);
}

void BM_PoseCellStepPathIntegrate(benchmark::State& state) {
  ratslam::PoseCellNetwork pc = Warm(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    pc.Step();
    pc.PathIntegrate(kTranslationM, kRotationRad);
    benchmark::ClobberMemory();
  }
  Counters(state, pc);
}

BENCHMARK(BM_PoseCellStep)->ArgName("dim_xy")->Arg(21)->Arg(30)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PoseCellStepPathIntegrate)
    ->ArgName("dim_xy")
    ->Arg(21)
    ->Arg(30)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
