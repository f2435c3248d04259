// The Simulation's sensor part: odometry from wheel angles or the true planar motion, range
// sensors and silence, and the fixed order of its noise draws (odometry, then the laser).
#include "sensor_suite.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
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
  f.vehicle.SetEuler(0, 0, yaw_rad);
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
  double last_yaw_rad = 0;
  for (int i = 0; i < 4; ++i) {
    const bool silent = i == 2;
    SensorFrame f = At(0.5 * i, 0, 0.1 * i);
    s.MeasureOdometry(std::nullopt, &f);
    s.SampleRanges(w, silent ? std::vector<std::string>{"laser"} : std::vector<std::string>{}, &f);
    // The yaw derived from the frame's quaternion (0.1 i up to rounding).
    double t = i == 0 ? 0 : 0.5, rot = i == 0 ? 0 : f.vehicle.yaw_rad() - last_yaw_rad;
    last_yaw_rad = f.vehicle.yaw_rad();
    ApplyOdometryNoise(c.odometry_noise, &t, &rot, replica);
    EXPECT_EQ(f.odometry->translation_m, t) << i;
    EXPECT_EQ(f.odometry->rotation_rad, rot) << i;
    if (silent) continue;
    LaserScan scan = ideal.Scan(w);
    ApplyLaserNoise(c.laser_noise, 8.0, &scan, replica);
    EXPECT_EQ(f.ranges[0].ranges_m, scan.ranges_m) << i;
  }
}


// Truth holds MuJoCo's own quaternion and derives the angles from it: for a tumbling body and a
// site turned on it, the derived Euler angles equal those of MuJoCo's rotation matrix bit for bit.
constexpr char kTumbler[] = R"(
<mujoco>
  <worldbody>
    <body name="b" pos="1 2 3" euler="10 20 30">
      <freejoint/><geom size="0.1"/><site name="s" pos="0.1 0.2 0.3" euler="5 -40 70"/>
    </body>
  </worldbody>
</mujoco>)";

TEST(Truth, DerivesTheAnglesOfMujocosMatrixFromItsQuaternion) {
  World w = World::FromString(kTumbler, "tumbler.xml");
  const int body = w.BodyId("b");
  const int site = mj_name2id(w.model(), mjOBJ_SITE, "s");
  ASSERT_GE(site, 0);
  const auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  int negative_w = 0;
  for (int step = 0; step < 3000; ++step) {
    w.data()->qvel[3] = 1.0, w.data()->qvel[4] = 0.5, w.data()->qvel[5] = 0.3;  // keep it spinning
    w.Step();
    RefreshKinematics(w);
    negative_w += w.data()->xquat[4 * body] < 0;
    for (const bool is_site : {false, true}) {
      const int id = is_site ? site : body;
      const TruthState t = Truth(w, id, is_site);
      const double* r = is_site ? w.data()->site_xmat + 9 * id : w.data()->xmat + 9 * id;
      const geometry::Matrix3 m{{r[0], r[1], r[2]}, {r[3], r[4], r[5]}, {r[6], r[7], r[8]}};
      const geometry::EulerZyx want = geometry::EulerFromRotation(m), got = t.Euler();
      ASSERT_TRUE(same(got.roll_rad, want.roll_rad) && same(got.pitch_rad, want.pitch_rad) &&
                  same(got.yaw_rad, want.yaw_rad))
          << (is_site ? "site" : "body") << " at step " << step;
      ASSERT_GE(t.qw, 0) << "one sign for one rotation";
      ASSERT_NEAR(t.qw * t.qw + t.qx * t.qx + t.qy * t.qy + t.qz * t.qz, 1, 1e-12);
    }
  }
  EXPECT_GT(negative_w, 0) << "MuJoCo's own quaternion had w < 0 at some step: the sign rule ran";
}

TEST(Truth, RotationFromUnitQuaternionIsMujocosBitForBit) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n;
  for (int i = 0; i < 100000; ++i) {
    double q[4] = {n(rng), n(rng), n(rng), n(rng)};
    mju_normalize4(q);
    double want[9];
    mju_quat2Mat(want, q);
    const geometry::Matrix3 got =
        geometry::RotationFromUnitQuaternion(geometry::Quaternion(q[0], q[1], q[2], q[3]));
    for (int k = 0; k < 9; ++k) {
      const double g = got(k / 3, k % 3);
      ASSERT_EQ(std::memcmp(&g, &want[k], sizeof g), 0) << "entry " << k << " of sample " << i;
    }
  }
}

TEST(Truth, EulerSettersRoundTrip) {
  TruthState t;
  t.SetEuler(0.1, -0.2, 3.0);
  EXPECT_NEAR(t.roll_rad(), 0.1, 1e-14);
  EXPECT_NEAR(t.pitch_rad(), -0.2, 1e-14);
  EXPECT_NEAR(t.yaw_rad(), 3.0, 1e-14);
  t.SetOrientation(geometry::Quaternion(-2, 0, 0, -2));  // not unit, w < 0: yaw +90 deg
  EXPECT_DOUBLE_EQ(t.qw, std::sqrt(0.5));
  EXPECT_DOUBLE_EQ(t.qz, std::sqrt(0.5));
  EXPECT_NEAR(t.yaw_rad(), geometry::kPi / 2, 1e-15);
}

}  // namespace
}  // namespace ratsim::sim
