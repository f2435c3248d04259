// Indoor worlds (lab, campus): loading, determinism, free route, lights out.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>

#include <cmath>
#include <filesystem>
#include <string>

#include "ratsim/geometry/angles.h"
#include "ratsim/sim/lights.h"
#include "ratsim/sim/renderer.h"
#include "ratsim/sim/route.h"
#include "ratsim/worlds/campus.h"
#include "ratsim/worlds/lab.h"
#include "ratsim/worlds/world_catalog.h"

namespace fs = std::filesystem;
using namespace ratsim;

namespace {

fs::path AssetDir() {
  static const fs::path dir = fs::temp_directory_path() / ("ratsim_indoor_test_" + std::to_string(::getpid()));
  return dir;
}

// The generated textures go when the test program ends (one folder per process: ctest runs
// these tests in parallel).
class RemoveAssetDir : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(AssetDir(), ec);
  }
};
[[maybe_unused]] ::testing::Environment* const kRemoveAssetDir =
    ::testing::AddGlobalTestEnvironment(new RemoveAssetDir);

sim::CameraView RouteView(const worlds::WorldRoute& r, double s) {
  const sim::Route route(r.waypoints, r.options);
  const sim::RouteSample p = route.At(s);
  sim::CameraView v;
  v.pos_m = {p.x_m, p.y_m, r.camera_height_m};
  v.forward = {std::cos(p.heading_rad), std::sin(p.heading_rad), 0};
  v.fovy_deg = r.camera_fovy_deg;
  return v;
}

double Mean(const cv::Mat& bgr) {
  const cv::Scalar m = cv::mean(bgr);
  return (m[0] + m[1] + m[2]) / 3;
}

class IndoorWorld : public ::testing::TestWithParam<std::string> {};

TEST_P(IndoorWorld, LoadsForTwoSeedsDeterministically) {
  const std::string name = GetParam();
  const std::string a = worlds::WorldMjcf(name, 2, AssetDir());
  const std::string a2 = worlds::WorldMjcf(name, 2, AssetDir());
  const std::string b = worlds::WorldMjcf(name, 7, AssetDir());
  EXPECT_EQ(a, a2);
  EXPECT_NE(a, b);
  sim::World wa = sim::World::FromString(a, name + ".xml");
  sim::World wa2 = sim::World::FromString(a2, name + ".xml");
  sim::World wb = sim::World::FromString(b, name + ".xml");
  EXPECT_LT(wa.model()->ngeom, 80) << "static scenery should stay merged";
  auto renderer = sim::MakeRenderer();
  const worlds::WorldRoute r = worlds::WorldRouteOf(name);
  const sim::CameraView v = RouteView(r, 3.0);
  const cv::Mat ia = renderer->Render(wa, v, 120, 100).bgr.clone();
  const cv::Mat ia2 = renderer->Render(wa2, v, 120, 100).bgr.clone();
  const cv::Mat ib = renderer->Render(wb, v, 120, 100).bgr.clone();
  ASSERT_EQ(ia.total(), ia2.total());
  EXPECT_EQ(0, std::memcmp(ia.data, ia2.data, ia.total() * ia.elemSize()));
  EXPECT_GT(cv::norm(ia, ib, cv::NORM_L1), 0.0);
  EXPECT_GT(Mean(ia), 40.0);  // lit, not black
}

TEST_P(IndoorWorld, RouteKeepsRobotFootprintClear) {
  const std::string name = GetParam();
  for (std::uint64_t seed : {2ull, 7ull}) {
    sim::World w = sim::World::FromString(worlds::WorldMjcf(name, seed, AssetDir()), name + ".xml");
    mj_forward(w.model(), w.data());
    const worlds::WorldRoute r = worlds::WorldRouteOf(name);
    const sim::RoutePlan plan(sim::Route(r.waypoints, r.options), r.variation, seed);
    const double lap = plan.route().length_m();
    const double radius = 0.3;  // Pioneer-like footprint (0.455 x 0.38 m) plus a margin
    const double step = lap > 100 ? 0.5 : 0.25;
    int checked = 0;
    for (double d = lap; d < 2 * lap; d += step) {  // a varied lap: lateral offsets at their bound
      const sim::PathTarget t = plan.At(d);
      for (double z : {0.1, 0.45}) {
        for (int k = 0; k < 8; ++k) {
          const double a = k * geometry::kPi / 4;
          const mjtNum p[3] = {t.sample.x_m, t.sample.y_m, z};
          const mjtNum dir[3] = {std::cos(a), std::sin(a), 0};
          int geom = -1;
          const double hit = mj_ray(w.model(), w.data(), p, dir, nullptr, 1, -1, &geom);
          ASSERT_TRUE(hit < 0 || hit > radius)
              << name << " seed " << seed << ": obstacle " << hit << " m from the route at ("
              << t.sample.x_m << ", " << t.sample.y_m << ") geom " << geom;
          ++checked;
        }
      }
    }
    EXPECT_GT(checked, 100);
  }
}

INSTANTIATE_TEST_SUITE_P(Worlds, IndoorWorld, ::testing::Values("lab", "campus"));

TEST(Lab, LightsOutIsDarkAndLightsOnRestores) {
  sim::World w = sim::World::FromString(worlds::WorldMjcf("lab", 2, AssetDir()), "lab.xml");
  auto renderer = sim::MakeRenderer();
  const sim::CameraView v = RouteView(worlds::LabRoute(), 5.0);
  const cv::Mat lit = renderer->Render(w, v, 120, 100).bgr.clone();
  worlds::LabLightsOut(w);
  sim::RenderOptions dark;
  dark.skybox = false;
  const double mean_dark = Mean(renderer->Render(w, v, 120, 100, dark).bgr);
  EXPECT_LT(mean_dark, 10.0);
  EXPECT_LT(mean_dark, 0.1 * Mean(lit));
  worlds::LabLightsOn(w);
  const cv::Mat again = renderer->Render(w, v, 120, 100).bgr;
  EXPECT_EQ(0, std::memcmp(lit.data, again.data, lit.total() * lit.elemSize()));
}

TEST(Campus, NightDarkensTheCourtyardAndAllLightsOffIsDark) {
  sim::World w = sim::World::FromString(worlds::WorldMjcf("campus", 2, AssetDir()), "campus.xml");
  auto renderer = sim::MakeRenderer();
  const sim::CameraView v = RouteView(worlds::CampusRoute(), 80.0);  // outdoors
  const double day = Mean(renderer->Render(w, v, 120, 100).bgr);
  sim::RenderOptions dark;
  dark.skybox = false;
  worlds::CampusNight(w);
  const double night = Mean(renderer->Render(w, v, 120, 100, dark).bgr);
  EXPECT_LT(night, 0.5 * day);
  sim::SwitchOffAllLights(w);
  EXPECT_LT(Mean(renderer->Render(w, v, 120, 100, dark).bgr), 5.0);
  worlds::CampusDay(w);
  EXPECT_NEAR(Mean(renderer->Render(w, v, 120, 100).bgr), day, 0.5);
}

}  // namespace
