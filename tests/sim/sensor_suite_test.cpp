// The Simulation's sensor part: odometry from wheel angles or the true planar motion, range
// sensors and silence, and the fixed order of its noise draws (odometry, then the laser).
#include "sensor_suite.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ratsim/geometry/angles.h"

namespace ratsim::sim {
namespace {

// A wall 2.9 m ahead of a laser site 0.5 m above the floor.
constexpr char kWall[] = R"(
<mujoco>
  <option timestep="0.002"/>
  <worldbody>
    <geom type="plane" size="5 5 0.1"/>
    <geom type="box" pos="3 0 1" size="0.1 3 1"/>
    <body name="robot" pos="0 0 0.5"><site name="laser"/></body>
  </worldbody>
</mujoco>)";

World Wall() {
  World w = World::FromString(kWall, "wall.xml");
  mj_forward(w.model(), w.data());
  return w;
}

SimulationConfig NoiseFree() {
  SimulationConfig c;
  c.odometry = true;
  c.odometry_noise = {0, 0, 0};
  return c;
}

SensorFrame At(double x_m, double y_m, double yaw_rad) {
  SensorFrame f;
  f.vehicle.x_m = x_m;
  f.vehicle.y_m = y_m;
  f.vehicle.yaw_rad = yaw_rad;
  return f;
}

TEST(SensorSuite, PlanarOdometryIsTheSignedMotionSinceTheLastFrame) {
  World w = Wall();
  SensorSuite s(w, NoiseFree(), std::nullopt, 1);
  SensorFrame f = At(0, 0, 0);
  s.MeasureOdometry(std::nullopt, &f);  // the first frame: no motion yet
  EXPECT_EQ(f.true_odometry->translation_m, 0);
  f = At(3, 4, 0.5);  // 5 m, forward of the new heading
  s.MeasureOdometry(std::nullopt, &f);
  EXPECT_DOUBLE_EQ(f.true_odometry->translation_m, 5);
  EXPECT_DOUBLE_EQ(f.true_odometry->rotation_rad, 0.5);
  EXPECT_EQ(f.odometry->translation_m, f.true_odometry->translation_m);  // no noise configured
  f = At(0, 0, 0.5);  // straight back: reversing
  s.MeasureOdometry(std::nullopt, &f);
  EXPECT_DOUBLE_EQ(f.true_odometry->translation_m, -5);
  EXPECT_DOUBLE_EQ(f.true_odometry->rotation_rad, 0);
  f = At(0, 0, 3.0);
  s.MeasureOdometry(std::nullopt, &f);
  f = At(0, 0, -3.0);  // across +-pi: +0.283 rad, not -6 rad
  s.MeasureOdometry(std::nullopt, &f);
  EXPECT_NEAR(f.true_odometry->rotation_rad, 2 * geometry::kPi - 6.0, 1e-12);
}

TEST(SensorSuite, WheelOdometryWhenTheRobotHasEncoders) {
  World w = Wall();
  SensorSuite s(w, NoiseFree(), WheelOdometry(0.1, 0.4), 1);
  SensorFrame f = At(0, 0, 0);
  s.MeasureOdometry(std::array<double, 2>{0, 0}, &f);
  EXPECT_EQ(f.true_odometry->translation_m, 0);
  f = At(9, 9, 0);  // the truth is not used: the wheels are
  s.MeasureOdometry(std::array<double, 2>{1, 1}, &f);  // both wheels 0.1 m
  EXPECT_NEAR(f.true_odometry->translation_m, 0.1, 1e-12);
  EXPECT_NEAR(f.true_odometry->rotation_rad, 0, 1e-12);
  s.MeasureOdometry(std::array<double, 2>{1, 2}, &f);  // the right wheel alone, 0.1 m
  EXPECT_NEAR(f.true_odometry->translation_m, 0.05, 1e-12);
  EXPECT_NEAR(f.true_odometry->rotation_rad, 0.1 / 0.4, 1e-12);
}

TEST(SensorSuite, NoOdometryWhenTheConfigHasNone) {
  World w = Wall();
  SimulationConfig c = NoiseFree();
  c.odometry = false;
  SensorSuite s(w, c, std::nullopt, 1);
  SensorFrame f = At(1, 0, 0);
  s.MeasureOdometry(std::nullopt, &f);
  EXPECT_FALSE(f.odometry || f.true_odometry);
}

TEST(SensorSuite, LaserSeesTheWallAndSilenceDeliversNothing) {
  World w = Wall();
  SimulationConfig c = NoiseFree();
  c.laser = LaserConfig{};
  c.laser_noise = {0, 0};
  SensorSuite s(w, c, std::nullopt, 1);
  SensorFrame f;
  s.SampleRanges(w, {}, &f);
  ASSERT_EQ(f.ranges.size(), 1u);
  const RangeSample& r = f.ranges[0];
  EXPECT_EQ(r.name, "laser");
  ASSERT_EQ(r.ranges_m.size(), 181u);
  EXPECT_NEAR(r.ranges_m[90], 2.9, 1e-9);  // the middle beam points along x
  EXPECT_NEAR(r.angles_rad[90], 0, 1e-12);
  EXPECT_NEAR(r.pose.z_m, 0.5, 1e-12);
  EXPECT_FALSE(r.silent);
  SensorFrame quiet;
  s.SampleRanges(w, {"sonar", "laser"}, &quiet);
  EXPECT_TRUE(quiet.ranges[0].silent);
  EXPECT_TRUE(quiet.ranges[0].ranges_m.empty() && quiet.ranges[0].no_return.empty());
  StreamInfo info;
  s.Describe(w, &info);
  ASSERT_EQ(info.ranges.size(), 1u);
  EXPECT_EQ(info.ranges[0].angles_rad, r.angles_rad);
  EXPECT_EQ(info.ranges[0].max_range_m, 8.0);
}

TEST(SensorSuite, NoiseDrawsOdometryThenLaserAndNothingWhileSilent) {
  World w = Wall();
  SimulationConfig c;
  c.odometry = true;
  c.laser = LaserConfig{};
  const std::uint64_t seed = 23;
  SensorSuite s(w, c, std::nullopt, seed);
  // The same draws by hand, from a copy of the engine.
  std::mt19937_64 replica(seed);
  const Laser ideal(w, SensorMount::Site(w, "laser"), LaserConfig{});
  for (int i = 0; i < 4; ++i) {
    const bool silent = i == 2;
    SensorFrame f = At(0.5 * i, 0, 0.1 * i);
    s.MeasureOdometry(std::nullopt, &f);
    s.SampleRanges(w, silent ? std::vector<std::string>{"laser"} : std::vector<std::string>{}, &f);
    double t = i == 0 ? 0 : 0.5, rot = i == 0 ? 0 : 0.1 * i - 0.1 * (i - 1);
    ApplyOdometryNoise(c.odometry_noise, &t, &rot, replica);
    EXPECT_EQ(f.odometry->translation_m, t) << i;
    EXPECT_EQ(f.odometry->rotation_rad, rot) << i;
    if (silent) continue;
    LaserScan scan = ideal.Scan(w);
    ApplyLaserNoise(c.laser_noise, 8.0, &scan, replica);
    EXPECT_EQ(f.ranges[0].ranges_m, scan.ranges_m) << i;
  }
}

}  // namespace
}  // namespace ratsim::sim
