// Simulation throughput: physics + rendering + ray sensors per world, with each world's vehicle
// and sensor set at the seeds' resolutions (tools/cli/world_setups.cpp), and rendering and rays
// alone. Frames per second are reported as the `frames_per_s` counter; real-time factors are
// frames_per_s / the sensor rate (12 Hz aerial, 15 Hz car, 10 Hz robot).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <tuple>

#include "ratsim/scenarios/world_setup.h"
#include "ratsim/sim/range_sensors.h"
#include "ratsim/sim/renderer.h"
#include "ratsim/sim/simulation.h"

namespace {

namespace fs = std::filesystem;
using ratsim::sim::Simulation;

const fs::path& AssetDir() {
  static const fs::path dir = fs::temp_directory_path() / "ratsim_bench_sim_assets";
  return dir;
}

// One simulation per world, shadow and culling setting, built once (world generation writes
// textures). Never destroyed: their GL contexts would be torn down after Mesa's own exit-time
// teardown, which crashed the process at exit.
Simulation& SimulationFor(const std::string& world, bool shadows, bool culling = true) {
  static auto& cache =
      *new std::map<std::tuple<std::string, bool, bool>, std::unique_ptr<Simulation>>();
  auto& slot = cache[{world, shadows, culling}];
  if (!slot) {
    ratsim::scenarios::WorldSetup s = ratsim::scenarios::DefaultWorldSetup(world, 1, AssetDir() / world);
    s.simulation.render.shadows = shadows;
    s.simulation.render.frustum_culling = culling;
    slot = std::make_unique<Simulation>(s.simulation);
    slot->AdvanceTo(s.settle_s);
  }
  return *slot;
}

const char* kWorlds[] = {"park", "suburb", "lab", "campus"};

bool Known(const std::string& world, benchmark::State& state) {
  const auto names = ratsim::worlds::WorldNames();
  if (std::find(names.begin(), names.end(), world) != names.end()) return true;
  state.SkipWithError(("no world named " + world).c_str());
  return false;
}

std::string Label(const std::string& world, benchmark::State& state) {
  return world + (state.range(1) ? " shadows on" : " shadows off") +
         (state.range(2) ? "" : " culling off");
}

// The world's full sensor set, frame after frame (physics between frames included).
void BM_SimulationFrame(benchmark::State& state) {
  const std::string world = kWorlds[state.range(0)];
  if (!Known(world, state)) return;
  Simulation& sim = SimulationFor(world, state.range(1) != 0, state.range(2) != 0);
  for (auto _ : state) benchmark::DoNotOptimize(sim.Next());
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                      benchmark::Counter::kIsRate);
  state.SetLabel(Label(world, state));
}
// culling:0 is the same run without frustum culling (RenderOptions::frustum_culling).
BENCHMARK(BM_SimulationFrame)
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1}, {1, 0}})
    ->ArgNames({"world", "shadows", "culling"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// One pinhole view at the seed-000 resolution from the world's vehicle camera: rendering only.
void BM_RenderPinhole240x200(benchmark::State& state) {
  const std::string world = kWorlds[state.range(0)];
  if (!Known(world, state)) return;
  Simulation& sim = SimulationFor(world, false);
  ratsim::sim::Renderer& r = *sim.renderer();
  const int cam = sim.world().CameraId(sim.config().cameras.front().name);
  ratsim::sim::RenderOptions o;
  o.shadows = state.range(1) != 0;
  o.frustum_culling = state.range(2) != 0;
  for (auto _ : state) benchmark::DoNotOptimize(r.Render(sim.world(), cam, 240, 200, o));
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                      benchmark::Counter::kIsRate);
  state.SetLabel(Label(world, state));
}
BENCHMARK(BM_RenderPinhole240x200)
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1}, {1, 0}})
    ->ArgNames({"world", "shadows", "culling"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The robot's laser in the lab: rays per second, against the collision boxes the world setup
// points it at (range 1) or against everything drawn, triangle meshes included (range 0).
void BM_LaserScanLab(benchmark::State& state) {
  Simulation& sim = SimulationFor("lab", false);
  ratsim::sim::LaserConfig config = *sim.config().laser;
  if (state.range(0) == 0) config.hit_groups = ratsim::sim::DefaultHitGroups();
  const ratsim::sim::Laser laser(sim.world(), ratsim::sim::SensorMount::Site(sim.world(), "laser"),
                                 config);
  for (auto _ : state) benchmark::DoNotOptimize(laser.Scan(sim.world()));
  state.counters["rays_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * laser.config().beams), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_LaserScanLab)->Arg(0)->Arg(1)->ArgName("proxies")->Unit(benchmark::kMicrosecond);

}  // namespace
