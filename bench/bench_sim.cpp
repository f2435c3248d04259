// Simulation throughput: physics + rendering + ray sensors per world, with each world's vehicle
// and sensor set at the papers' resolutions (tools/cli/world_setups.cpp), and rendering and rays
// alone. Frames per second are reported as the `frames_per_s` counter; real-time factors are
// frames_per_s / the sensor rate (12 Hz aerial, 15 Hz car, 10 Hz robot). The renderer backend is
// the process default (RATSIM_RENDER_BACKEND=egl for EGL); labels name it.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <random>
#include <memory>
#include <tuple>
#include <vector>

#include "ratsim/scenarios/world_setup.h"
#include "ratsim/sim/camera_effects.h"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include "ratsim/sim/fisheye.h"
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

// What a cached simulation is for: stepped frame after frame, or left where it settled (views).
enum class Use { kFrames, kViews };

// One simulation per world, shadow and culling setting and use, built once (world generation
// writes textures). Never destroyed: their GL contexts would be torn down after Mesa's own
// exit-time teardown, which crashed the process at exit.
Simulation& SimulationFor(const std::string& world, bool shadows, bool culling = true,
                          Use use = Use::kFrames, int render_threads = 2) {
  static auto& cache = *new std::map<std::tuple<std::string, bool, bool, Use, int>,
                                     std::unique_ptr<Simulation>>();
  auto& slot = cache[{world, shadows, culling, use, render_threads}];
  if (!slot) {
    ratsim::scenarios::WorldSetup s = ratsim::scenarios::DefaultWorldSetup(world, 1, AssetDir() / world);
    s.simulation.render.shadows = shadows;
    s.simulation.render.frustum_culling = culling;
    s.simulation.render_threads = render_threads;
    slot = std::make_unique<Simulation>(s.simulation);
    slot->AdvanceTo(s.settle_s);
    // One frame now, untimed: the renderer builds its GL context (textures, meshes) on first use.
    if (use == Use::kFrames) slot->Next();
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

std::string Label(const std::string& world, benchmark::State& state, int render_threads = 2) {
  return world + (state.range(1) ? " shadows on" : " shadows off") +
         (state.range(2) ? "" : " culling off") + (render_threads == 1 ? " 1 render thread" : "");
}

// Frames per repetition of BM_SimulationFrame, the same for every variant, so that culling on and
// off time the same frames (a frame's cost depends on where the vehicle is and on whether the
// radio link dropped it; with a time budget the faster variant would run further along the
// route): RATSIM_BENCH_FRAMES, default 48 (4 s of flight at 12 fps).
int FramesPerRun() {
  const char* e = std::getenv("RATSIM_BENCH_FRAMES");
  return e ? std::max(1, std::atoi(e)) : 48;
}

// The world's full sensor set, frame after frame (physics between frames included).
void BM_SimulationFrame(benchmark::State& state) {
  const std::string world = kWorlds[state.range(0)];
  if (!Known(world, state)) return;
  Simulation& sim = SimulationFor(world, state.range(1) != 0, state.range(2) != 0, Use::kFrames,
                                  static_cast<int>(state.range(3)));
  for (auto _ : state) benchmark::DoNotOptimize(sim.Next());
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                      benchmark::Counter::kIsRate);
  state.SetLabel(Label(world, state, static_cast<int>(state.range(3))) +
                 (sim.renderer() ? " " + sim.renderer()->backend() : ""));
}
// culling:0 is the same run without frustum culling (RenderOptions::frustum_culling); threads:1
// renders every camera on the calling thread (SimulationConfig::render_threads; only the park's
// two cameras can use a second).
BENCHMARK(BM_SimulationFrame)
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1}, {1, 0}, {2}})
    ->Args({0, 0, 1, 1})
    ->Args({0, 1, 1, 1})
    ->ArgNames({"world", "shadows", "culling", "threads"})
    ->Iterations(FramesPerRun())
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The vehicle camera's view at 16 times 2.5 s apart along the route (how much of a tiled world a
// view sees, hence its cost with culling, depends on where it looks), the same for every variant.
const std::vector<ratsim::sim::CameraView>& RouteViews(const std::string& world) {
  static auto& cache = *new std::map<std::string, std::vector<ratsim::sim::CameraView>>();
  auto& views = cache[world];
  if (views.empty()) {
    Simulation& sim = SimulationFor(world, false, true, Use::kViews);
    const int cam = sim.world().CameraId(sim.config().cameras.front().name);
    const double t0 = sim.time_s();
    for (int k = 0; k < 16; ++k) {
      sim.AdvanceTo(t0 + 2.5 * k);
      mj_forward(sim.world().model(), sim.world().data());  // camera pose of the stepped state
      views.push_back(ratsim::sim::FixedCameraView(sim.world(), cam));
    }
    sim.renderer()->Render(sim.world(), views.front(), 240, 200);  // GL context, untimed
  }
  return views;
}

// One pinhole at the resolution of Milford et al. 2011 from the world's vehicle camera, cycling
// through the route views: rendering only.
void BM_RenderPinhole240x200(benchmark::State& state) {
  const std::string world = kWorlds[state.range(0)];
  if (!Known(world, state)) return;
  Simulation& sim = SimulationFor(world, false, true, Use::kViews);
  const std::vector<ratsim::sim::CameraView>& views = RouteViews(world);
  ratsim::sim::Renderer& r = *sim.renderer();
  ratsim::sim::RenderOptions o;
  o.shadows = state.range(1) != 0;
  o.frustum_culling = state.range(2) != 0;
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(r.Render(sim.world(), views[k++ % views.size()], 240, 200, o));
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                      benchmark::Counter::kIsRate);
  state.SetLabel(Label(world, state) + " " + r.backend());
}
BENCHMARK(BM_RenderPinhole240x200)
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1}, {1, 0}})
    ->ArgNames({"world", "shadows", "culling"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// One of the quadrotor's 170-degree fisheye cameras at 240x200 in the park, cycling through the
// route views: its cube faces whole (crop:0) or cropped to what the image samples (crop:1), with
// culling on or off. Rendering and remapping only.
void BM_RenderFisheye240x200(benchmark::State& state) {
  Simulation& sim = SimulationFor("park", false, true, Use::kViews);
  const std::vector<ratsim::sim::CameraView>& views = RouteViews("park");
  ratsim::sim::FisheyeModel model{240, 200, 170, 0};
  model.crop_faces = state.range(0) != 0;
  const ratsim::sim::FisheyeRig rig(model);
  ratsim::sim::RenderOptions o;
  o.frustum_culling = state.range(1) != 0;
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(rig.Render(*sim.renderer(), sim.world(), views[k++ % views.size()], o));
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                      benchmark::Counter::kIsRate);
  state.counters["face_px"] = rig.face_pixels_rendered();
  state.SetLabel(std::string("park") + (model.crop_faces ? " cropped faces" : " whole faces") +
                 (o.frustum_culling ? "" : " culling off"));
}
BENCHMARK(BM_RenderFisheye240x200)
    ->ArgsProduct({{0, 1}, {1, 0}})
    ->ArgNames({"crop", "culling"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// What each part of the park costs a fisheye render, the bound of what a cheaper version of it
// (a coarser terrain far away, impostors for far trees) could save: one 170-degree 240x200 park
// fisheye along the route views (as BM_RenderFisheye240x200 crop:1 culling:1) with one part left
// out (its geoms moved to the undrawn group 5 of a simulation of its own). hidden: 0 nothing,
// 1 the terrain strips, 2 the vegetation (trees, bushes), 3 the streets, 4 buildings and props.
void BM_ParkFisheyeWithout(benchmark::State& state) {
  const int hidden = static_cast<int>(state.range(0));
  const char* const prefixes[][2] = {{"", ""}, {"terrain_", ""}, {"vegetation_", ""}, {"streets_", ""},
                                     {"buildings", "props_"}};
  static auto& cache = *new std::map<int, std::unique_ptr<Simulation>>();
  auto& slot = cache[hidden];
  if (!slot) {
    ratsim::scenarios::WorldSetup s = ratsim::scenarios::DefaultWorldSetup("park", 1, AssetDir() / "park");
    slot = std::make_unique<Simulation>(s.simulation);
    slot->AdvanceTo(s.settle_s);
    mjModel* m = slot->world().model();
    for (int g = 0; g < m->ngeom; ++g) {
      const char* name = mj_id2name(m, mjOBJ_GEOM, g);
      if (!name || hidden == 0) continue;
      for (const char* prefix : prefixes[hidden]) {
        if (*prefix && std::string(name).rfind(prefix, 0) == 0) m->geom_group[g] = 5;
      }
    }
  }
  Simulation& sim = *slot;
  const std::vector<ratsim::sim::CameraView>& views = RouteViews("park");
  const ratsim::sim::FisheyeRig rig(ratsim::sim::FisheyeModel{240, 200, 170, 0});
  ratsim::sim::RenderOptions o;
  o.geomgroup[5] = false;
  rig.Render(*sim.renderer(), sim.world(), views.front(), o);  // GL context, untimed
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(rig.Render(*sim.renderer(), sim.world(), views[k++ % views.size()], o));
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                      benchmark::Counter::kIsRate);
  const char* names[] = {"everything", "no terrain", "no vegetation", "no streets", "no buildings, props"};
  state.SetLabel(std::string("park fisheye, ") + names[hidden]);
}
BENCHMARK(BM_ParkFisheyeWithout)->DenseRange(0, 4)->ArgName("hidden")->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()->UseRealTime();

// One camera effect (docs/camera_effects.md) on a rendered 240x200 park view, cycling through the
// route views' renders: the per-pixel cost each adds to a frame. effect 0 is the float round trip
// alone (what lens and exposure share), 1 vignetting, 2 auto-exposure, 3 JPEG at quality 50,
// 4 the analog video link.
void BM_CameraEffect240x200(benchmark::State& state) {
  Simulation& sim = SimulationFor("park", false, true, Use::kViews);
  const std::vector<ratsim::sim::CameraView>& views = RouteViews("park");
  std::vector<cv::Mat> frames;
  for (const auto& v : views) frames.push_back(sim.renderer()->Render(sim.world(), v, 240, 200).bgr);
  const cv::Mat lens = ratsim::sim::VignetteGain(240, 200, 100, false, 0.5);
  ratsim::sim::AutoExposureConfig ae_config;
  ae_config.enabled = true;
  ratsim::sim::AutoExposure ae(ae_config);
  const ratsim::sim::AnalogVideoConfig analog{true, 4, 2, 0.7};
  std::mt19937_64 rng(1);
  const int effect = static_cast<int>(state.range(0));
  size_t k = 0;
  for (auto _ : state) {
    const cv::Mat& frame = frames[k % frames.size()];
    cv::Mat out;
    if (effect <= 2) {
      cv::Mat linear;
      frame.convertTo(linear, CV_32FC3);
      if (effect == 1) ratsim::sim::ApplyLensGain(lens, &linear);
      const double gain = effect == 2 ? ae.GainFor(k / 12.0, ratsim::sim::MeanLuma(linear)) : 1.0;
      out = ratsim::sim::ExposeFrame(linear, gain);
    } else {
      out = frame.clone();
      if (effect == 3) ratsim::sim::ApplyJpeg(50, &out);
      if (effect == 4) ratsim::sim::ApplyAnalogVideo(analog, &out, rng);
    }
    benchmark::DoNotOptimize(out.data);
    ++k;
  }
  const char* names[] = {"float round trip", "vignetting", "auto-exposure", "jpeg q50", "analog video"};
  state.SetLabel(std::string("park 240x200 ") + names[effect]);
}
BENCHMARK(BM_CameraEffect240x200)->DenseRange(0, 4)->ArgName("effect")->Unit(benchmark::kMicrosecond);

// Motion blur's cost: a 240x200 park pinhole exposed as sub_frames renders along the camera's
// motion (3 m/s forward, 0.5 rad/s yaw, 8 ms), averaged; sub_frames 1 is one render.
void BM_MotionBlurPinhole240x200(benchmark::State& state) {
  Simulation& sim = SimulationFor("park", false, true, Use::kViews);
  const std::vector<ratsim::sim::CameraView>& views = RouteViews("park");
  ratsim::sim::Renderer& r = *sim.renderer();
  const ratsim::sim::MotionBlurConfig blur{8, static_cast<int>(state.range(0))};
  const std::vector<double> offsets = ratsim::sim::SubFrameOffsets_s(blur);
  ratsim::sim::RenderOptions o;
  o.depth = false;
  size_t k = 0;
  for (auto _ : state) {
    const ratsim::sim::CameraView& view = views[k++ % views.size()];
    const std::array<double, 3> v = {3 * view.forward[0], 3 * view.forward[1], 0}, w = {0, 0, 0.5};
    cv::Mat linear = cv::Mat::zeros(200, 240, CV_32FC3);
    for (double t : offsets) {
      cv::accumulate(r.Render(sim.world(), ratsim::sim::MovedView(view, v, w, t), 240, 200, o).bgr, linear);
    }
    benchmark::DoNotOptimize(ratsim::sim::ExposeFrame(linear, 1.0 / offsets.size()).data);
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                      benchmark::Counter::kIsRate);
  state.SetLabel("park " + std::to_string(blur.sub_frames) + " sub-frames " + r.backend());
}
BENCHMARK(BM_MotionBlurPinhole240x200)->Arg(1)->Arg(3)->Arg(5)->ArgName("sub_frames")
    ->Unit(benchmark::kMillisecond)->UseRealTime();

// The park's full aerial set (two 170-degree fisheyes, link model) with every camera effect of
// scenarios/examples/aerial_park_camera_effects.yaml on both cameras (effects:1) or none
// (effects:0, the same as BM_SimulationFrame/world:0/shadows:0/culling:1/threads:2).
void BM_SimulationFrameCameraEffects(benchmark::State& state) {
  static auto& cache = *new std::map<bool, std::unique_ptr<Simulation>>();
  const bool effects = state.range(0) != 0;
  auto& slot = cache[effects];
  if (!slot) {
    ratsim::scenarios::WorldSetup s = ratsim::scenarios::DefaultWorldSetup("park", 1, AssetDir() / "park");
    for (auto& cam : s.simulation.cameras) {
      if (!effects) continue;
      cam.effects.vignetting.strength = 0.5;
      cam.effects.motion_blur = {8, 3};
      cam.effects.auto_exposure.enabled = true;
      cam.effects.jpeg.quality = 50;
      cam.effects.analog_video.enabled = true;
    }
    slot = std::make_unique<Simulation>(s.simulation);
    slot->AdvanceTo(s.settle_s);
    slot->Next();  // GL context, untimed
  }
  for (auto _ : state) benchmark::DoNotOptimize(slot->Next());
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                      benchmark::Counter::kIsRate);
  state.SetLabel(effects ? "park, every camera effect" : "park, no camera effect");
}
BENCHMARK(BM_SimulationFrameCameraEffects)->Arg(0)->Arg(1)->ArgName("effects")
    ->Iterations(FramesPerRun())->Unit(benchmark::kMillisecond)->UseRealTime();

// Each speed lever of docs/benchmarks_sim.md on or off, in one run, on the world's full sensor set
// (as BM_SimulationFrame/.../culling:1/threads:2 otherwise). lever:
//   0  today's defaults (every same-bytes lever on)
//   1  per-pixel work on one thread: OpenCV's threads off (cv::setNumThreads(1)), so camera and
//      depth noise and the depth read-back run in one pass each, as before (same bytes as 0)
//   2  per-row noise streams (CameraNoiseConfig::streams = kRow; other noise bytes)
//   3  fisheye cube faces of 3/4 the side (2 f -> 1.5 f; resampled images)
//   4  fisheye cube faces of half the side (f)
const char* const kLeverNames[] = {"defaults", "per-pixel work on one thread", "per-row noise streams",
                                   "fisheye faces 3/4", "fisheye faces 1/2"};

Simulation& LeverSimulation(const std::string& world, int lever) {
  static auto& cache = *new std::map<std::pair<std::string, int>, std::unique_ptr<Simulation>>();
  auto& slot = cache[{world, lever}];
  if (!slot) {
    ratsim::scenarios::WorldSetup s = ratsim::scenarios::DefaultWorldSetup(world, 1, AssetDir() / world);
    for (auto& cam : s.simulation.cameras) {
      if (lever == 2) cam.noise.streams = ratsim::sim::NoiseStreams::kRow;
      if ((lever == 3 || lever == 4) && cam.fisheye) {
        const ratsim::sim::FisheyeModel m{cam.width_px, cam.height_px, cam.fisheye_fov_deg, 0};
        cam.fisheye_face_px = static_cast<int>(std::lround((lever == 3 ? 1.5 : 1.0) * m.focal_px()));
      }
    }
    slot = std::make_unique<Simulation>(s.simulation);
    slot->AdvanceTo(s.settle_s);
    slot->Next();  // GL context, untimed
  }
  return *slot;
}

void BM_SimulationLever(benchmark::State& state) {
  const std::string world = kWorlds[state.range(0)];
  if (!Known(world, state)) return;
  const int lever = static_cast<int>(state.range(1));
  Simulation& sim = LeverSimulation(world, lever);
  const int threads_before = cv::getNumThreads();
  if (lever == 1) cv::setNumThreads(1);
  for (auto _ : state) benchmark::DoNotOptimize(sim.Next());
  cv::setNumThreads(threads_before);
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                      benchmark::Counter::kIsRate);
  state.SetLabel(world + " " + kLeverNames[lever]);
}
BENCHMARK(BM_SimulationLever)
    ->ArgsProduct({{0, 2, 3}, {0, 1, 2}})
    ->Args({0, 3})
    ->Args({0, 4})
    ->ArgNames({"world", "lever"})
    ->Iterations(FramesPerRun())
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()  // CPU time of every thread (llvmpipe's, OpenCV's): the work per frame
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
