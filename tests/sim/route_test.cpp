#include "ratsim/sim/route.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "ratsim/geometry/angles.h"
#include "ratsim/sim/seeded_random.h"

namespace ratsim::sim {
namespace {

using geometry::kPi;

Route Rectangle(double w, double h, double r, double z = 0) {
  return Route({{0, 0, z}, {w, 0, z}, {w, h, z}, {0, h, z}}, {true, r});
}

double AngleDiff(double a, double b) { return std::remainder(a - b, 2 * kPi); }

TEST(SeededRandom, PortableAndInRange) {
  std::mt19937_64 a(42), b(42);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < 20000; ++i) {
    const double u = Uniform01(a);
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    EXPECT_EQ(u, Uniform01(b));
    const double g = Gaussian(a);
    EXPECT_EQ(g, Gaussian(b));
    sum += g;
    sum2 += g * g;
  }
  EXPECT_NEAR(sum / 20000, 0.0, 0.03);
  EXPECT_NEAR(sum2 / 20000, 1.0, 0.04);
  // The engine is specified bit-exactly; so is our mapping: the first value for seed 42.
  std::mt19937_64 c(42);
  EXPECT_EQ(Uniform01(c), static_cast<double>(std::mt19937_64(42)() >> 11) * 0x1.0p-53);
  EXPECT_NE(MixSeed(1, 0), MixSeed(1, 1));
  EXPECT_NE(MixSeed(1, 0), MixSeed(2, 0));
}

TEST(Route, RoundedRectangleLengthAndCurvature) {
  const Route r = Rectangle(10, 6, 1);
  EXPECT_NEAR(r.length_m(), 2 * (10 + 6) - 8 * 1 + 2 * kPi * 1, 1e-9);
  // s = 0 is on the first leg after the first corner's arc, heading +x.
  const RouteSample s0 = r.At(0);
  EXPECT_NEAR(s0.x_m, 1, 1e-12);
  EXPECT_NEAR(s0.y_m, 0, 1e-12);
  EXPECT_NEAR(s0.heading_rad, 0, 1e-12);
  EXPECT_EQ(s0.curvature_per_m, 0);
  // Middle of the first corner arc (after 8 m straight): radius 1, left turn, 45 degrees.
  const RouteSample c = r.At(8 + kPi / 4);
  EXPECT_NEAR(c.curvature_per_m, 1.0, 1e-12);
  EXPECT_NEAR(c.heading_rad, kPi / 4, 1e-9);
  EXPECT_NEAR(std::hypot(c.x_m - 9, c.y_m - 1), 1.0, 1e-9);
  // Wraps.
  EXPECT_NEAR(r.At(r.length_m() + 2).x_m, r.At(2).x_m, 1e-9);
  EXPECT_NEAR(r.At(-1).y_m, r.At(r.length_m() - 1).y_m, 1e-9);
}

TEST(Route, ContinuousPositionAndHeading) {
  // A pentagon with one very short leg: the corner radius must shrink to fit.
  const Route r({{0, 0, 2}, {20, 0, 2}, {20.5, 0.4, 3}, {15, 12, 4}, {-3, 8, 2}}, {true, 4});
  const double ds = 0.01;
  RouteSample prev = r.At(0);
  for (double s = ds; s <= r.length_m() + 1e-9; s += ds) {
    const RouteSample p = r.At(s);
    const double step = std::hypot(p.x_m - prev.x_m, p.y_m - prev.y_m);
    ASSERT_LE(step, ds + 1e-9) << s;
    ASSERT_GE(step, ds * 0.999 - 1e-9) << s;
    const double k_max = std::max(std::fabs(p.curvature_per_m), std::fabs(prev.curvature_per_m));
    ASSERT_LE(std::fabs(AngleDiff(p.heading_rad, prev.heading_rad)), k_max * ds + 1e-9) << s;
    // Heading matches the chord direction.
    const double chord = std::atan2(p.y_m - prev.y_m, p.x_m - prev.x_m);
    const double mid = prev.heading_rad + 0.5 * AngleDiff(p.heading_rad, prev.heading_rad);
    ASSERT_LT(std::fabs(AngleDiff(chord, mid)), 0.01) << s;
    ASSERT_LT(std::fabs(p.z_m - prev.z_m), 0.01) << s;
    prev = p;
  }
  // Closes on itself.
  const RouteSample end = r.At(r.length_m() - 1e-9), start = r.At(0);
  EXPECT_NEAR(end.x_m, start.x_m, 1e-6);
  EXPECT_NEAR(end.y_m, start.y_m, 1e-6);
  EXPECT_NEAR(end.z_m, start.z_m, 1e-6);
}

TEST(Route, ProjectInvertsAt) {
  const Route r = Rectangle(10, 6, 1.5);
  for (double s = 0; s < r.length_m(); s += 0.37) {
    const RouteSample p = r.At(s);
    // Points offset to the left by 0.3 m project back to the same s.
    const double x = p.x_m - 0.3 * std::sin(p.heading_rad), y = p.y_m + 0.3 * std::cos(p.heading_rad);
    EXPECT_NEAR(r.Project(x, y), s, 1e-6) << s;
    EXPECT_NEAR(r.Project(x, y, s + 0.5, 2.0), s, 1e-6) << s;
  }
  // A window keeps the projection on the nearby stretch: the route's far leg is closer but
  // outside it.
  EXPECT_NEAR(r.Project(5, 5.9, 1.0, 2.0), 3.0, 1e-9);  // clamped to the window's end
}

TEST(Route, OpenRouteClampsAndKeepsEnds) {
  const Route r({{0, 0}, {10, 0}, {10, 10}}, {false, 2});
  EXPECT_NEAR(r.length_m(), 20 - 4 + kPi, 1e-9);
  EXPECT_NEAR(r.At(-5).x_m, 0, 1e-12);
  EXPECT_NEAR(r.At(1e6).y_m, 10, 1e-9);
  EXPECT_NEAR(r.At(1e6).x_m, 10, 1e-9);
}

TEST(Route, RejectsDegenerateInput) {
  EXPECT_THROW(Route({{0, 0}, {1, 0}}, {true, 1}), std::invalid_argument);
  EXPECT_THROW(Route({{0, 0}, {0, 0}}, {false, 1}), std::invalid_argument);
  EXPECT_THROW(Route({{0, 0}, {1, 0}, {1, 1}}, {true, -1}), std::invalid_argument);
}

RouteVariation Varied() {
  RouteVariation v;
  v.lateral_offset_max_m = 1.5;
  v.altitude_offset_max_m = 0.8;
  v.speed_factor_spread = 0.2;
  v.heading_jitter_max_rad = 0.1;
  v.correlation_length_m = 8;
  return v;
}

TEST(RoutePlan, LapsDifferWithinBounds) {
  const RoutePlan plan(Rectangle(40, 30, 5, 5), Varied(), 7);
  const double len = plan.route().length_m();
  double max_abs_lat = 0, max_abs_alt = 0, max_lap_diff = 0;
  double min_speed = 2, max_speed = 0, max_jitter = 0;
  for (double s = 0; s < len; s += 0.5) {
    for (int lap = 0; lap < 6; ++lap) {
      const PathTarget t = plan.At(lap * len + s);
      EXPECT_EQ(t.lap, lap);
      max_abs_lat = std::max(max_abs_lat, std::fabs(t.lateral_offset_m));
      max_abs_alt = std::max(max_abs_alt, std::fabs(t.altitude_offset_m));
      min_speed = std::min(min_speed, t.speed_factor);
      max_speed = std::max(max_speed, t.speed_factor);
      max_jitter = std::max(max_jitter, std::fabs(t.heading_jitter_rad));
      // The varied point is the base point moved by the offsets.
      const RouteSample b = plan.route().At(s);
      EXPECT_NEAR(std::hypot(t.sample.x_m - b.x_m, t.sample.y_m - b.y_m),
                  std::fabs(t.lateral_offset_m), 1e-9);
      EXPECT_NEAR(t.sample.z_m - b.z_m, t.altitude_offset_m, 1e-12);
      if (lap > 0) {
        const PathTarget p = plan.At((lap - 1) * len + s);
        max_lap_diff = std::max(max_lap_diff, std::fabs(t.lateral_offset_m - p.lateral_offset_m));
      }
    }
  }
  EXPECT_LE(max_abs_lat, 1.5 + 1e-12);
  EXPECT_GT(max_abs_lat, 0.5);  // not all zero
  EXPECT_LE(max_abs_alt, 0.8 + 1e-12);
  EXPECT_GT(max_abs_alt, 0.2);
  EXPECT_GE(min_speed, 0.8 - 1e-12);
  EXPECT_LE(max_speed, 1.2 + 1e-12);
  EXPECT_LT(min_speed, 0.95);
  EXPECT_GT(max_speed, 1.05);
  EXPECT_LE(max_jitter, 0.1 + 1e-12);
  EXPECT_GT(max_lap_diff, 0.5);  // the same place is passed differently on different laps
  // Lap 0 starts on the base route.
  EXPECT_EQ(plan.At(0).lateral_offset_m, 0);
  EXPECT_EQ(plan.At(0).altitude_offset_m, 0);
}

TEST(RoutePlan, VariedPathIsSmoothAcrossLaps) {
  const RoutePlan plan(Rectangle(40, 30, 5, 5), Varied(), 11);
  const double len = plan.route().length_m(), ds = 0.02;
  PathTarget prev = plan.At(0);
  for (double d = ds; d < 3 * len; d += ds) {
    const PathTarget t = plan.At(d);
    const double step = std::hypot(t.sample.x_m - prev.sample.x_m, t.sample.y_m - prev.sample.y_m);
    ASSERT_LT(step, 2 * ds) << d;
    // Analytic heading and curvature agree with finite differences of the varied path.
    const double chord = std::atan2(t.sample.y_m - prev.sample.y_m, t.sample.x_m - prev.sample.x_m);
    ASSERT_LT(std::fabs(AngleDiff(chord, prev.sample.heading_rad)), 0.02) << d;
    const double k_fd = AngleDiff(t.sample.heading_rad, prev.sample.heading_rad) / step;
    // Between the two ends' curvatures (the route's own curvature jumps at arc ends).
    const double tol = 0.01 + 0.05 * std::fabs(k_fd);
    ASSERT_GE(k_fd, std::min(t.sample.curvature_per_m, prev.sample.curvature_per_m) - tol) << d;
    ASSERT_LE(k_fd, std::max(t.sample.curvature_per_m, prev.sample.curvature_per_m) + tol) << d;
    prev = t;
  }
}

TEST(RoutePlan, SeedDecidesEverything) {
  const Route r = Rectangle(40, 30, 5, 5);
  const RoutePlan a(r, Varied(), 3), b(r, Varied(), 3), c(r, Varied(), 4);
  bool any_diff = false;
  for (double d = 0; d < 4 * r.length_m(); d += 1.3) {
    const PathTarget ta = a.At(d), tb = b.At(d), tc = c.At(d);
    EXPECT_EQ(ta.sample.x_m, tb.sample.x_m);
    EXPECT_EQ(ta.sample.y_m, tb.sample.y_m);
    EXPECT_EQ(ta.sample.z_m, tb.sample.z_m);
    EXPECT_EQ(ta.speed_factor, tb.speed_factor);
    EXPECT_EQ(ta.heading_jitter_rad, tb.heading_jitter_rad);
    any_diff |= ta.sample.x_m != tc.sample.x_m || ta.sample.y_m != tc.sample.y_m;
  }
  EXPECT_TRUE(any_diff);
}

TEST(RoutePlan, ProjectFindsVariedPathPoint) {
  const RoutePlan plan(Rectangle(40, 30, 5, 5), Varied(), 5);
  const double len = plan.route().length_m();
  for (double d = 0.5; d < 2 * len; d += 3.1) {
    const PathTarget t = plan.At(d);
    const double x = t.sample.x_m - 0.2 * std::sin(t.sample.heading_rad);
    const double y = t.sample.y_m + 0.2 * std::cos(t.sample.heading_rad);
    EXPECT_NEAR(plan.Project(x, y, d - 1.0, 10), d, 0.02) << d;
  }
}

TEST(RoutePlan, NoVariationIsTheBaseRoute) {
  const RoutePlan plan(Rectangle(10, 6, 1), RouteVariation{}, 1);
  for (double d = 0; d < 30; d += 0.7) {
    const PathTarget t = plan.At(d);
    const RouteSample b = plan.route().At(d);
    EXPECT_NEAR(t.sample.x_m, b.x_m, 1e-12);
    EXPECT_NEAR(t.sample.y_m, b.y_m, 1e-12);
    EXPECT_NEAR(t.sample.curvature_per_m, b.curvature_per_m, 1e-12);
    EXPECT_EQ(t.speed_factor, 1.0);
  }
}

}  // namespace
}  // namespace ratsim::sim

namespace ratsim::sim {
namespace {

// A circle sampled by 48 waypoints with 1 m corner arcs: every curvature break is under a metre
// from the next, yet the laps must still vary (each break used to pin the offset).
TEST(RoutePlan, DenselySampledCurveStillVaries) {
  std::vector<Waypoint> ring;
  for (int i = 0; i < 48; ++i) {
    const double a = 2 * kPi * i / 48;
    ring.push_back({30 * std::cos(a), 30 * std::sin(a), 3});
  }
  RouteVariation v;
  v.lateral_offset_max_m = 1.0;
  v.correlation_length_m = 20;
  const RoutePlan plan(Route(ring, {true, 1.0}), v, 11);
  const double len = plan.route().length_m();
  double max_offset = 0;
  for (double d = len; d < 4 * len; d += 0.5) {
    const double off = std::fabs(plan.At(d).lateral_offset_m);
    EXPECT_LE(off, 1.0 + 1e-9);
    max_offset = std::max(max_offset, off);
  }
  EXPECT_GT(max_offset, 0.3);
}

}  // namespace
}  // namespace ratsim::sim
