// Outdoor worlds: loading for several seeds, determinism of MJCF text and rendered images, the
// park's base-station site, routes clear of static scenery (above the park's terrain, on the
// suburb's roads), the park's aliased variant and the suburb's parked-car variant.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <opencv2/core.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "ratsim/geometry/angles.h"
#include "ratsim/sim/renderer.h"
#include "ratsim/sim/route.h"
#include "ratsim/worlds/world_catalog.h"

namespace ratsim::worlds {
namespace {

std::filesystem::path AssetDir() {
  return std::filesystem::temp_directory_path() / "ratsim_outdoor_worlds_test";
}

cv::Mat RenderSmall(sim::World& world, sim::Renderer& renderer, const sim::CameraView& view) {
  UploadHeightFields(world, renderer);
  renderer.ForgetModel();
  return renderer.Render(world, view, 64, 48).bgr.clone();
}

bool SameBytes(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() &&
         std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

sim::CameraView StartView(const std::string& name) {
  const WorldRoute r = WorldRouteOf(name);
  const sim::Route route(r.waypoints, r.options);
  const sim::RouteSample s = route.At(5);
  sim::CameraView v;
  v.pos_m = {s.x_m, s.y_m, name == "park" ? s.z_m : r.camera_height_m};
  v.forward = {std::cos(s.heading_rad), std::sin(s.heading_rad), -0.1};
  v.fovy_deg = r.camera_fovy_deg;
  return v;
}

double Ray(const sim::World& w, const double p[3], const double dir[3], int* geom) {
  const mjtByte groups[mjNGROUP] = {1, 1, 1, 0, 0, 0};  // all but vehicles
  return mj_ray(w.model(), w.data(), p, dir, groups, 1, -1, geom);
}

class OutdoorWorld : public ::testing::TestWithParam<std::string> {};

// A few dozen pieces of scenery (tiles the renderer can cull), not thousands of small geoms: mj_ray
// and the per-geom cost of drawing grow with the count.
TEST_P(OutdoorWorld, LoadsForTwoSeedsWithFewGeoms) {
  const std::string name = GetParam();
  for (std::uint64_t seed : {0ull, 77ull}) {
    sim::World w = LoadWorld(name, seed, AssetDir());
    EXPECT_LT(w.model()->ngeom, 150) << name << " seed " << seed;
    EXPECT_GT(w.model()->nmeshface, 1000);
  }
}

TEST_P(OutdoorWorld, SameSeedSameTextAndImageDifferentSeedDiffers) {
  const std::string name = GetParam();
  const std::string a = WorldMjcf(name, 3, AssetDir());
  const std::string b = WorldMjcf(name, 3, AssetDir());
  const std::string c = WorldMjcf(name, 4, AssetDir());
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  auto renderer = sim::MakeRenderer();
  auto load = [&](const std::string& text, std::uint64_t seed) {
    sim::World w = sim::World::FromString(text, name + ".xml");
    FinishWorld(w, name, seed);
    return w;
  };
  sim::World wa = load(a, 3);
  const cv::Mat ia = RenderSmall(wa, *renderer, StartView(name));
  sim::World wb = load(b, 3);
  const cv::Mat ib = RenderSmall(wb, *renderer, StartView(name));
  sim::World wc = load(c, 4);
  const cv::Mat ic = RenderSmall(wc, *renderer, StartView(name));
  EXPECT_TRUE(SameBytes(ia, ib));
  EXPECT_FALSE(SameBytes(ia, ic));
}

// Frustum culling leaves out the tiles a view does not see and not a byte more: views along the
// route in six directions (a fisheye's faces and more), shadows off and on, and the overview.
TEST_P(OutdoorWorld, CullingLeavesImagesUnchanged) {
  const std::string name = GetParam();
  sim::World w = LoadWorld(name, 1, AssetDir());
  auto renderer = sim::MakeRenderer();
  UploadHeightFields(w, *renderer);
  const WorldRoute r = WorldRouteOf(name);
  const sim::Route route(r.waypoints, r.options);
  int culled = 0;
  for (double d : {5.0, 0.4 * route.length_m()}) {
    const sim::RouteSample s = route.At(d);
    for (const auto& [yaw, pitch] : {std::pair{0.0, -0.1}, {geometry::kPi / 2, 0.0}, {geometry::kPi, 0.2},
                                     {-geometry::kPi / 2, 0.0}, {0.0, -1.5}, {0.3, 1.5}}) {
      sim::CameraView v;
      v.pos_m = {s.x_m, s.y_m, name == "park" ? s.z_m : r.camera_height_m};
      const double h = s.heading_rad + yaw;
      v.forward = {std::cos(pitch) * std::cos(h), std::cos(pitch) * std::sin(h), std::sin(pitch)};
      v.up = {-std::sin(pitch) * std::cos(h), -std::sin(pitch) * std::sin(h), std::cos(pitch)};
      v.fovy_deg = 90;
      for (bool shadows : {false, true}) {
        sim::RenderOptions on, off;
        on.shadows = off.shadows = shadows;
        off.frustum_culling = false;
        const sim::Frame a = renderer->Render(w, v, 96, 72, off);
        const sim::Frame b = renderer->Render(w, v, 96, 72, on);
        EXPECT_TRUE(SameBytes(a.bgr, b.bgr)) << name << " d=" << d << " yaw " << yaw;
        EXPECT_TRUE(SameBytes(a.depth_m, b.depth_m)) << name << " d=" << d << " yaw " << yaw;
        culled += b.stats.geoms_culled;
      }
    }
  }
  sim::RenderOptions no_culling;
  no_culling.frustum_culling = false;
  const sim::Frame a = renderer->Render(w, "overview", 96, 72, no_culling);
  const sim::Frame b = renderer->Render(w, "overview", 96, 72);
  EXPECT_TRUE(SameBytes(a.bgr, b.bgr));
  EXPECT_TRUE(SameBytes(a.depth_m, b.depth_m));
  EXPECT_GT(culled, 100) << name;
}

INSTANTIATE_TEST_SUITE_P(Worlds, OutdoorWorld, ::testing::Values("park", "suburb"));

TEST(Park, BaseStationSiteStandsOnTheMast) {
  sim::World w = LoadWorld("park", 0, AssetDir());
  const int id = w.SiteId("base_station");
  const double* p = w.data()->site_xpos + 3 * id;
  EXPECT_GT(p[2], 10);  // on top of the mast
  const double down[3] = {0, 0, -1};
  const double from[3] = {p[0] + 3, p[1] + 3, p[2]};
  int g = -1;
  EXPECT_GT(Ray(w, from, down, &g), 10);  // the ground is far below
}

// The flight loop with per-lap variation keeps 1.5-4.5 m above the terrain and clear of
// everything static, for several seeds.
TEST(Park, LoopFlightStaysAboveTerrainAndClear) {
  const WorldRoute r = WorldRouteOf("park");
  for (const auto& [seed, variant] : {std::pair{0ull, ""}, {5ull, ""}, {0ull, "aliased"}}) {
    SCOPED_TRACE(std::string("variant '") + variant + "' seed " + std::to_string(seed));
    sim::World w = LoadWorld("park", seed, AssetDir(), {variant});
    const sim::RoutePlan plan(sim::Route(r.waypoints, r.options), r.variation, seed + 1000);
    const double L = plan.route().length_m();
    double lo = 1e9, hi = 0, max_lateral = 0;
    for (double d = 0; d < 3 * L; d += 1.0) {
      const sim::PathTarget t = plan.At(d), n = plan.At(d + 1.0);
      const double p[3] = {t.sample.x_m, t.sample.y_m, t.sample.z_m + t.altitude_offset_m};
      const double q[3] = {n.sample.x_m, n.sample.y_m, n.sample.z_m + n.altitude_offset_m};
      const double down[3] = {0, 0, -1};
      int g = -1;
      const double h = Ray(w, p, down, &g);
      ASSERT_GE(h, 0) << "nothing below at d=" << d;
      lo = std::min(lo, h);
      max_lateral = std::max(max_lateral, std::abs(t.lateral_offset_m));
      hi = std::max(hi, h);
      // Clear ahead and 0.4 m to every side (the airframe).
      double v[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
      const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      for (double& x : v) x /= len;
      const double ahead = Ray(w, p, v, &g);
      EXPECT_TRUE(ahead < 0 || ahead > len + 0.4) << "hit geom " << g << " at d=" << d;
      for (int k = 0; k < 4; ++k) {
        const double a = k * geometry::kPi / 2 + t.sample.heading_rad;
        const double s[3] = {std::cos(a), std::sin(a), 0};
        const double side = Ray(w, p, s, &g);
        EXPECT_TRUE(side < 0 || side > 0.4) << "geom " << g << " within 0.4 m at d=" << d;
      }
    }
    EXPECT_GT(lo, 1.5);
    EXPECT_LT(hi, 4.5);
    EXPECT_GT(max_lateral, 0.3);  // the laps really differ
  }
}

// Every route point is over a road or a junction, and a car-sized box along the route hits
// nothing static (parked cars, kerbs, trees, houses) in either variant.
TEST(Suburb, RoutesStayOnRoadsAndClear) {
  for (const std::string variant : {"day1", "weeks_later"}) {
    sim::World w = LoadWorld("suburb", 1, AssetDir(), {variant});
    const int roads = w.GeomId("roads"), junctions = w.GeomId("junctions");
    for (const std::string& route_name : WorldRouteNames("suburb")) {
      if (variant != "day1" && route_name != "loop") continue;  // time: one variant on the tour
      const WorldRoute r = WorldRouteOf("suburb", route_name);
      const sim::RoutePlan plan(sim::Route(r.waypoints, r.options), r.variation, 1001);
      const double L = plan.route().length_m();
      if (route_name == "tour") {
        EXPECT_GT(L, 2000);
      }
      for (double d = 0; d < L; d += 2.5) {
        const sim::PathTarget t = plan.At(d);
        const double c = std::cos(t.sample.heading_rad), s = std::sin(t.sample.heading_rad);
        const double top[3] = {t.sample.x_m, t.sample.y_m, 3};
        const double down[3] = {0, 0, -1};
        int g = -1;
        ASSERT_GT(Ray(w, top, down, &g), 0);
        EXPECT_TRUE(g == roads || g == junctions)
            << route_name << " d=" << d << " over geom " << g;
        for (double lat : {-0.95, 0.95}) {
          for (double z : {0.3, 1.2}) {
            const double p[3] = {t.sample.x_m - s * lat, t.sample.y_m + c * lat, z};
            const double fwd[3] = {c, s, 0};
            const double hit = Ray(w, p, fwd, &g);
            EXPECT_TRUE(hit < 0 || hit > 2.5)
                << route_name << " " << variant << " d=" << d << " hits geom " << g;
          }
        }
      }
    }
  }
}

// "aliased" is its own world (other MJCF, other image, its own texture files), deterministic, and
// leaves the default park alone: the default's text is the same whether or not the variant was
// built first into the same asset directory.
TEST(Park, AliasedVariantIsDeterministicAndLeavesTheDefaultAlone) {
  ASSERT_EQ(WorldVariants("park"), std::vector<std::string>{"aliased"});
  const std::string plain = WorldMjcf("park", 0, AssetDir());
  const std::string a = WorldMjcf("park", 0, AssetDir(), {"aliased"});
  const std::string b = WorldMjcf("park", 0, AssetDir(), {"aliased"});
  EXPECT_EQ(a, b);
  EXPECT_NE(a, plain);
  EXPECT_EQ(WorldMjcf("park", 0, AssetDir(), {""}), plain);
  // One repeated grass tile instead of the four strips of the non-repeating ground.
  EXPECT_NE(a.find("park_aliased_0_grass.png"), std::string::npos);
  EXPECT_EQ(a.find("park_0_"), std::string::npos);  // never overwrites the default's files
  EXPECT_EQ(a.find("ground_0.png"), std::string::npos);
  EXPECT_NE(plain.find("park_0_ground_0.png"), std::string::npos);
  EXPECT_EQ(plain.find("aliased"), std::string::npos);
  EXPECT_THROW(WorldMjcf("park", 0, AssetDir(), {"weeks_later"}), std::invalid_argument);

  auto renderer = sim::MakeRenderer();
  auto load = [&](const std::string& text) {
    sim::World w = sim::World::FromString(text, "park.xml");
    FinishWorld(w, "park", 0);
    return w;
  };
  sim::World wa = load(a), wb = load(b), wp = load(plain);
  const cv::Mat ia = RenderSmall(wa, *renderer, StartView("park"));
  const cv::Mat ib = RenderSmall(wb, *renderer, StartView("park"));
  const cv::Mat ip = RenderSmall(wp, *renderer, StartView("park"));
  EXPECT_TRUE(SameBytes(ia, ib));
  EXPECT_FALSE(SameBytes(ia, ip));
}

// The variant's point: its trees are one shape, so two grid cells a whole number of grid steps
// apart, seen from the same offset, look nearly alike, far more so than in the default park.
// Views look straight down over tree-grid points (5 m x 6 m grid) away from the loop.
TEST(Park, AliasedTreesRepeatOnTheGrid) {
  auto renderer = sim::MakeRenderer();
  // 10 m above the ground between four grid trees, so hills do not change the scale.
  auto view_at = [](const sim::World& w, double x, double y) {
    const double from[3] = {x + 2.5, y + 3, 30}, down[3] = {0, 0, -1};
    int g = -1;
    const double ground_z = 30 - Ray(w, from, down, &g);
    sim::CameraView v;
    v.pos_m = {x, y, ground_z + 10};
    v.forward = {0, 0, -1};
    v.up = {0, 1, 0};
    v.fovy_deg = 40;
    return v;
  };
  auto mean_abs_diff = [](const cv::Mat& p, const cv::Mat& q) {
    cv::Mat d;
    cv::absdiff(p, q, d);
    const cv::Scalar m = cv::mean(d);
    return (m[0] + m[1] + m[2]) / 3;
  };
  double diff[2];
  for (int k = 0; k < 2; ++k) {
    sim::World w = LoadWorld("park", 0, AssetDir(), {k == 0 ? "aliased" : ""});
    UploadHeightFields(w, *renderer);
    renderer->ForgetModel();
    // Two tree-grid points 30 m apart (5 tree rows, 8 grass tiles) in the park's west.
    const cv::Mat p = renderer->Render(w, view_at(w, -37.5, 15), 64, 64).bgr.clone();
    const cv::Mat q = renderer->Render(w, view_at(w, -37.5, -15), 64, 64).bgr.clone();
    diff[k] = mean_abs_diff(p, q);
  }
  EXPECT_LT(diff[0], 0.5 * diff[1]) << "mean abs difference, aliased " << diff[0] << ", default " << diff[1];
}

TEST(Suburb, WeeksLaterMovesOnlyTheParkedCars) {
  const std::string a = WorldMjcf("suburb", 1, AssetDir(), {"day1"});
  const std::string b = WorldMjcf("suburb", 1, AssetDir(), {"weeks_later"});
  const std::string d = WorldMjcf("suburb", 1, AssetDir());
  EXPECT_EQ(a, d);  // day1 is the default
  // Everything but the parked cars' meshes is the same text.
  auto without_cars = [](std::string x) {
    for (size_t p; (p = x.find("<mesh name=\"parked_cars")) != std::string::npos;) {
      x.erase(p, x.find("/>", p) + 2 - p);
    }
    return x;
  };
  EXPECT_NE(a, b);
  EXPECT_EQ(without_cars(a), without_cars(b));
  EXPECT_THROW(WorldMjcf("suburb", 1, AssetDir(), {"tomorrow"}), std::invalid_argument);
}

}  // namespace
}  // namespace ratsim::worlds
