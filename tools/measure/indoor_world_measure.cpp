// Indoor worlds: example renders, render speed and place recognition along the route.
//   indoor_world_measure snap WORLD SEED OUT_DIR        renders a few views as PNG
//   indoor_world_measure fps WORLD SEED                 fps at 240x200 and 640x480, shadows off/on
//   indoor_world_measure recall WORLD SEED [dark|night] recall at >= 99 % precision, 3 laps
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "ratslam/image.h"
#include "ratslam/params.h"
#include "ratslam/view_templates.h"
#include "ratsim/sim/lights.h"
#include "ratsim/sim/renderer.h"
#include "ratsim/sim/route.h"
#include "ratsim/worlds/campus.h"
#include "ratsim/worlds/lab.h"
#include "ratsim/worlds/world_catalog.h"

namespace fs = std::filesystem;
using namespace ratsim;

namespace {

sim::CameraView ViewAt(const worlds::WorldRoute& r, const sim::PathTarget& t) {
  sim::CameraView v;
  const double h = t.sample.heading_rad + t.heading_jitter_rad;
  v.pos_m = {t.sample.x_m, t.sample.y_m, r.camera_height_m};
  v.forward = {std::cos(h), std::sin(h), 0};
  v.up = {0, 0, 1};
  v.fovy_deg = r.camera_fovy_deg;
  return v;
}

void Darken(const std::string& world_name, const std::string& condition, sim::World& w) {
  if (condition.empty()) return;
  if (world_name == "lab") worlds::LabLightsOut(w);
  if (world_name == "campus") worlds::CampusNight(w);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s snap|fps|recall WORLD SEED [OUT_DIR|dark|night]\n", argv[0]);
    return 2;
  }
  const std::string mode = argv[1], name = argv[2];
  const std::uint64_t seed = std::stoull(argv[3]);
  const std::string extra = argc > 4 ? argv[4] : "";
  const fs::path assets = fs::temp_directory_path() / "ratsim_world_assets";
  const auto t0 = std::chrono::steady_clock::now();
  const std::string mjcf = worlds::WorldMjcf(name, seed, assets);
  sim::World world = sim::World::FromString(mjcf, name + ".xml");
  const auto t1 = std::chrono::steady_clock::now();
  const mjModel* m = world.model();
  std::printf("%s seed %llu: generated+loaded in %.2f s, %d geoms, %d meshes (%d vertices, %d faces), %d lights, MJCF %zu bytes\n",
              name.c_str(), static_cast<unsigned long long>(seed),
              std::chrono::duration<double>(t1 - t0).count(), m->ngeom, m->nmesh, m->nmeshvert,
              m->nmeshface, m->nlight, mjcf.size());
  const worlds::WorldRoute wr = worlds::WorldRouteOf(name);
  sim::RoutePlan plan(sim::Route(wr.waypoints, wr.options), wr.variation, seed);
  const double lap = plan.route().length_m();
  std::printf("route %.1f m\n", lap);
  auto renderer = sim::MakeRenderer();

  if (mode == "snap") {
    const fs::path out = extra.empty() ? fs::path("/tmp") : fs::path(extra);
    fs::create_directories(out);
    const int n = argc > 5 ? std::stoi(argv[5]) : 8;
    for (int i = 0; i < n; ++i) {
      const sim::PathTarget t = plan.At(lap * i / n);
      sim::Frame f = renderer->Render(world, ViewAt(wr, t), 320, 240);
      char file[256];
      std::snprintf(file, sizeof file, "%s_%d.png", name.c_str(), i);
      cv::imwrite((out / file).string(), f.bgr);
    }
    Darken(name, "dark", world);
    sim::RenderOptions dark;
    dark.skybox = false;
    sim::Frame f = renderer->Render(world, ViewAt(wr, plan.At(0)), 320, 240, dark);
    cv::imwrite((out / (name + "_dark.png")).string(), f.bgr);
    // Overview from a corner, high up.
    sim::CameraView v;
    v.pos_m = {wr.waypoints[0].x_m - 1.5, wr.waypoints[0].y_m - 1.5, 2.6};
    v.forward = {wr.waypoints[2].x_m - v.pos_m[0], wr.waypoints[2].y_m - v.pos_m[1], -2.2};
    v.fovy_deg = 70;
    if (name != "lab") { v.pos_m[2] = 25; v.forward[2] = -20; }
    if (name == "lab") worlds::LabLightsOn(world);
    if (name == "campus") worlds::CampusDay(world);
    f = renderer->Render(world, v, 640, 480);
    cv::imwrite((out / (name + "_overview.png")).string(), f.bgr);
    return 0;
  }

  if (mode == "fps") {
    for (int size = 0; size < 2; ++size) {
      const int W = size ? 640 : 240, H = size ? 480 : 200;
      for (int shadows = 0; shadows < 2; ++shadows) {
        sim::RenderOptions o;
        o.shadows = shadows;
        const int frames = 120;
        renderer->Render(world, ViewAt(wr, plan.At(0)), W, H, o);
        const auto a = std::chrono::steady_clock::now();
        for (int i = 0; i < frames; ++i) renderer->Render(world, ViewAt(wr, plan.At(lap * i / frames)), W, H, o);
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
        std::printf("fps %dx%d shadows %s: %.0f\n", W, H, shadows ? "on " : "off", frames / s);
      }
    }
    return 0;
  }

  if (mode == "recall") {
    ratslam::ViewTemplateParams p = ratslam::AerialPreset().templates;
    p.expectation = false;
    ratslam::ViewTemplates vt(p);
    const double spacing = wr.frame_spacing_m;
    struct Tpl { double x, y; };
    std::vector<Tpl> tpl;
    sim::RenderOptions o;
    // Lap 1 (plan lap 0): every frame becomes a template.
    for (double d = 0; d < lap; d += spacing) {
      const sim::PathTarget t = plan.At(d);
      sim::Frame f = renderer->Render(world, ViewAt(wr, t), 240, 200, o);
      vt.Learn(vt.Prepare(ratslam::ToGray(f.bgr, 240, 200)), static_cast<int64_t>(tpl.size()));
      tpl.push_back({t.sample.x_m, t.sample.y_m});
    }
    if (!extra.empty()) { Darken(name, extra, world); o.skybox = false; }
    struct Q { double d; bool ok; };
    std::vector<Q> q;
    for (double d = lap; d < 3 * lap; d += spacing) {
      const sim::PathTarget t = plan.At(d);
      sim::Frame f = renderer->Render(world, ViewAt(wr, t), 240, 200, o);
      const ratslam::PreparedFrame pf = vt.Prepare(ratslam::ToGray(f.bgr, 240, 200));
      double best = 1e9; int bi = -1;
      for (int j = 0; j < vt.size(); ++j) {
        const double dj = vt.Difference(pf, j);
        if (dj < best) { best = dj; bi = j; }
      }
      const double ex = tpl[bi].x - t.sample.x_m, ey = tpl[bi].y - t.sample.y_m;
      q.push_back({best, std::hypot(ex, ey) <= wr.place_tolerance_m});
    }
    std::sort(q.begin(), q.end(), [](const Q& a, const Q& b) { return a.d < b.d; });
    int tp = 0, fp = 0, best_tp = 0; double best_thr = 0; int correct = 0;
    for (const Q& e : q) correct += e.ok;
    for (size_t i = 0; i < q.size(); ++i) {
      (q[i].ok ? tp : fp)++;
      if (i + 1 < q.size() && q[i + 1].d == q[i].d) continue;
      if (tp >= 0.99 * (tp + fp) && tp > best_tp) { best_tp = tp; best_thr = q[i].d; }
    }
    std::printf("%s%s: %zu templates, %zu query frames, nearest template correct %.3f, recall at >=99%% precision %.3f (D <= %.4f), median D %.4f\n",
                name.c_str(), extra.empty() ? "" : (" " + extra).c_str(), tpl.size(), q.size(),
                static_cast<double>(correct) / q.size(), static_cast<double>(best_tp) / q.size(), best_thr,
                q[q.size() / 2].d);
    return 0;
  }
  return 2;
}
