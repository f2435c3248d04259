// Timed measurement of the outdoor worlds (not a test): render rate with shadows on and off, and
// place recognition along the world's loop with the slam core's template matcher (no
// expectation), in the default light and with the sun moved.
//
//   outdoor_world_measure snap   WORLD OUT_DIR [SEED]   example frames along the loop (PNG)
//   outdoor_world_measure fps    WORLD [SEED]
//   outdoor_world_measure recall WORLD [SEED] [sun] [shadows]
//       sun: from lap 2 on the sun stands at 33 deg elevation, 90 deg further round;
//       shadows: render with shadow maps; weeks_later: laps after the first in that variant; wide: twice the route's suggested lap-to-lap variation
#include <mujoco/mujoco.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "ratsim/geometry/angles.h"
#include "ratslam/image.h"
#include "ratslam/params.h"
#include "ratslam/view_templates.h"
#include "ratsim/sim/renderer.h"
#include "ratsim/sim/route.h"
#include "ratsim/worlds/outdoor_sun.h"
#include "ratsim/worlds/world_catalog.h"

namespace {

using namespace ratsim;

struct Setup {
  std::string world;
  int width, height;
  double fps;           // camera frame rate
  double speed;         // m/s
  double pitch_deg;     // camera looking down
  int laps;
  double tol_m, tol_deg;
  ratslam::PipelineParams params;
};

Setup SetupFor(const std::string& world) {
  if (world == "park") {
    return {world, 240, 200, 12, 3, 10, 3, 5, 360, ratslam::AerialPreset()};
  }
  return {world, 320, 240, 15, 10, 2, 2, 25, 30, ratslam::RoadPreset()};
}

sim::CameraView View(const sim::PathTarget& t, const worlds::WorldRoute& r, const Setup& s) {
  sim::CameraView v;
  const double h = t.sample.heading_rad + t.heading_jitter_rad;
  const double p = s.pitch_deg * geometry::kPi / 180;
  v.pos_m = {t.sample.x_m, t.sample.y_m,
             s.world == "park" ? t.sample.z_m + t.altitude_offset_m : r.camera_height_m};
  v.forward = {std::cos(h) * std::cos(p), std::sin(h) * std::cos(p), -std::sin(p)};
  v.up = {0, 0, 1};
  v.fovy_deg = r.camera_fovy_deg;
  return v;
}

std::string RouteName(const std::string& world) { return world == "park" ? "loop" : "loop"; }

void MoveSun(sim::World& w, double elevation, double azimuth) {
  mjModel* m = w.model();
  const int id = w.LightId("sun");
  double d[3];
  worlds::outdoor::SunDirection(elevation, azimuth, d);
  for (int k = 0; k < 3; ++k) m->light_dir[3 * id + k] = d[k];
  mj_forward(m, w.data());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s snap|fps|recall WORLD [...]\n", argv[0]);
    return 2;
  }
  const std::string mode = argv[1], world_name = argv[2];
  const Setup s = SetupFor(world_name);
  std::uint64_t seed = world_name == "park" ? 0 : 1;
  if (mode != "snap" && argc > 3) seed = std::stoull(argv[3]);
  if (mode == "snap" && argc > 4) seed = std::stoull(argv[4]);
  const auto t0 = std::chrono::steady_clock::now();
  sim::World world = worlds::LoadWorld(world_name, seed, "/tmp/ratsim_outdoor_assets");
  const double gen_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  auto renderer = sim::MakeRenderer();
  worlds::UploadHeightFields(world, *renderer);
  std::printf("%s seed %llu: %d geoms, %d mesh vertices, %d mesh faces, generated+loaded in %.2f s\n",
              world_name.c_str(), static_cast<unsigned long long>(seed), world.model()->ngeom,
              world.model()->nmeshvert, world.model()->nmeshface, gen_s);
  worlds::WorldRoute wr = worlds::WorldRouteOf(world_name, RouteName(world_name));
  for (int i = 3; i < argc; ++i) {
    if (std::string(argv[i]) == "wide") {  // twice the suggested lap-to-lap variation
      wr.variation.lateral_offset_max_m *= 2;
      wr.variation.altitude_offset_max_m *= 2;
      wr.variation.heading_jitter_max_rad *= 2;
    }
  }
  sim::RoutePlan plan(sim::Route(wr.waypoints, wr.options), wr.variation, seed + 1000);
  std::printf("route: %.1f m\n", plan.route().length_m());

  if (mode == "snap") {
    const std::string out = argv[3];
    const int n = 8;
    std::vector<cv::Mat> rows[2];
    for (int i = 0; i < n; ++i) {
      const sim::PathTarget t = plan.At(plan.route().length_m() * i / n);
      sim::RenderOptions o;
      const sim::Frame f = renderer->Render(world, View(t, wr, s), 320, 240, o);
      cv::imwrite(out + "/" + world_name + "_" + std::to_string(i) + ".png", f.bgr);
      rows[i / 4].push_back(f.bgr);
    }
    cv::Mat a, b, grid;
    cv::hconcat(rows[0], a);
    cv::hconcat(rows[1], b);
    cv::vconcat(a, b, grid);
    cv::imwrite(out + "/" + world_name + "_grid.png", grid);
    if (world.model()->ncam > 0) {
      const sim::Frame f = renderer->Render(world, 0, 320, 240);
      cv::imwrite(out + "/" + world_name + "_overview.png", f.bgr);
    }
    return 0;
  }
  if (mode == "fps") {
    for (bool shadows : {false, true}) {
      sim::RenderOptions o;
      o.shadows = shadows;
      const int n = 150;
      renderer->Render(world, View(plan.At(0), wr, s), s.width, s.height, o);
      const auto a = std::chrono::steady_clock::now();
      for (int i = 0; i < n; ++i) {
        renderer->Render(world, View(plan.At(i * 0.7), wr, s), s.width, s.height, o);
      }
      const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
      std::printf("%dx%d shadows %s: %.1f fps\n", s.width, s.height, shadows ? "on " : "off",
                  n / dt);
    }
    return 0;
  }
  // recall
  bool sun = false, shadows = false, later = false;
  for (int i = 4; i < argc; ++i) {
    sun = sun || std::string(argv[i]) == "sun";
    shadows = shadows || std::string(argv[i]) == "shadows";
    later = later || std::string(argv[i]) == "weeks_later";
  }
  // weeks_later: laps after the first are driven in the world's "weeks_later" variant.
  sim::World later_world =
      later ? worlds::LoadWorld(world_name, seed, "/tmp/ratsim_outdoor_assets", {"weeks_later"})
            : worlds::LoadWorld(world_name, seed, "/tmp/ratsim_outdoor_assets");
  sim::RenderOptions ro;
  ro.shadows = shadows;
  ratslam::ViewTemplateParams vp = s.params.templates;
  vp.expectation = false;
  ratslam::ViewTemplates vt(vp);
  std::vector<std::array<double, 3>> tpos;  // x, y, heading of each template
  struct Score {
    double d;
    bool ok;
  };
  std::vector<Score> scores;
  const double L = plan.route().length_m();
  double dist = 0;
  long frame = 0;
  const auto a = std::chrono::steady_clock::now();
  while (dist < s.laps * L) {
    const sim::PathTarget t = plan.At(dist);
    if (t.lap == 1 && sun && scores.empty()) MoveSun(world, 33, 225 + 90);
    const sim::CameraView v = View(t, wr, s);
    sim::World& w = later && t.lap > 0 ? later_world : world;
    if (later && t.lap > 0 && scores.empty()) {
      renderer->ForgetModel();
      worlds::UploadHeightFields(w, *renderer);
    }
    const sim::Frame f = renderer->Render(w, v, s.width, s.height, ro);
    const cv::Mat gray = ratslam::ToGray(f.bgr, s.params.odometry.image_width_px,
                                         s.params.odometry.image_height_px);
    const ratslam::PreparedFrame pf = vt.Prepare(gray);
    const double hd = t.sample.heading_rad + t.heading_jitter_rad;
    if (t.lap == 0) {
      const ratslam::TemplateMatch m = vt.Process(pf, frame);
      if (m.learnt) tpos.push_back({v.pos_m[0], v.pos_m[1], hd});
    } else {
      const ratslam::TemplateMatch m = vt.Match(pf);
      if (m.best_id >= 0) {
        const auto& p = tpos[m.best_id];
        const double dd = std::hypot(p[0] - v.pos_m[0], p[1] - v.pos_m[1]);
        const double dh = std::abs(std::remainder(p[2] - hd, 2 * geometry::kPi)) * 180 / geometry::kPi;
        scores.push_back({m.score, dd <= s.tol_m && dh <= s.tol_deg});
      }
    }
    dist += s.speed * t.speed_factor / s.fps;
    ++frame;
  }
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
  std::sort(scores.begin(), scores.end(), [](const Score& x, const Score& y) { return x.d < y.d; });
  int tp = 0, best_tp = 0, n_ok = 0;
  double best_thr = 0;
  for (const Score& sc : scores) n_ok += sc.ok;
  for (size_t i = 0; i < scores.size(); ++i) {
    tp += scores[i].ok;
    const double prec = static_cast<double>(tp) / (i + 1);
    if (prec >= 0.99 && tp > best_tp) {
      best_tp = tp;
      best_thr = scores[i].d;
    }
  }
  std::printf("%s%s%s%s: %ld frames (%.1f fps incl. matching), %d templates from lap 1, %zu scored; "
              "nearest template correct %.3f; recall at >= 99%% precision %.3f (D <= %.4f)\n",
              world_name.c_str(), sun ? " (sun moved)" : "", shadows ? " (shadows)" : "",
              later ? " (weeks later)" : "", frame, frame / dt, vt.size(),
              scores.size(), static_cast<double>(n_ok) / scores.size(),
              static_cast<double>(best_tp) / scores.size(), best_thr);
  return 0;
}
