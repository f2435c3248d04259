#include "ratsim/sim/simulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace ratsim::sim {
namespace {

// A 10 x 8 m room with textured walls: enough for cameras, laser and sonar to see something.
constexpr char kRoom[] = R"(
<mujoco>
  <option timestep="0.002"/>
  <visual><headlight ambient="0.3 0.3 0.3" diffuse="0.2 0.2 0.2"/></visual>
  <asset>
    <texture name="checks" type="2d" builtin="checker" rgb1="0.8 0.8 0.8" rgb2="0.2 0.3 0.4"
             width="64" height="64"/>
    <material name="wall" texture="checks" texrepeat="4 1"/>
  </asset>
  <worldbody>
    <light name="ceiling" pos="0 0 3" dir="0 0 -1" diffuse="0.7 0.7 0.7"/>
    <geom name="floor" type="plane" size="5 4 0.1" rgba="0.5 0.45 0.4 1"/>
    <geom type="box" pos="5 0 1.5" size="0.1 4 1.5" material="wall"/>
    <geom type="box" pos="-5 0 1.5" size="0.1 4 1.5" material="wall"/>
    <geom type="box" pos="0 4 1.5" size="5 0.1 1.5" rgba="0.7 0.3 0.3 1"/>
    <geom type="box" pos="0 -4 1.5" size="5 0.1 1.5" rgba="0.3 0.6 0.3 1"/>
  </worldbody>
</mujoco>)";

SimulationConfig Config(uint64_t seed = 1) {
  SimulationConfig c;
  c.world_mjcf = kRoom;
  c.world_name = "room.xml";
  c.vehicle = VehicleKind::kDiffDrive;
  c.route = {{-2.5, -2}, {2.5, -2}, {2.5, 2}, {-2.5, 2}};
  c.route_options.corner_radius_m = 0.8;
  c.variation.lateral_offset_max_m = 0.2;
  c.variation.speed_factor_spread = 0.1;
  c.seed = seed;
  c.frame_rate_hz = 10;
  CameraSpec kinect;
  kinect.name = "kinect";
  kinect.width_px = 80;
  kinect.height_px = 60;
  kinect.depth = true;
  c.cameras = {kinect};
  c.laser = LaserConfig{};
  c.sonar = SonarConfig{};
  return c;
}

Event MakeEvent(const std::string& kind, double start, double end, double value = 0,
                const std::string& target = "") {
  Event e;
  e.kind = kind;
  e.start = start;
  e.end = end;
  e.value = value;
  e.target = target;
  return e;
}

double MeanIntensity(const cv::Mat& bgr) { return cv::mean(cv::mean(bgr))[0]; }

TEST(Simulation, StreamsEverySensorWithGroundTruth) {
  Simulation sim(Config());
  double travelled = 0, odometry = 0;
  TruthState last;
  for (int i = 0; i < 40; ++i) {
    const SensorFrame f = sim.Next();
    EXPECT_EQ(f.index, i);
    EXPECT_NEAR(f.time_s, 0.1 * i, 1e-9);
    ASSERT_EQ(f.cameras.size(), 1u);
    EXPECT_EQ(f.cameras[0].bgr.size(), cv::Size(80, 60));
    EXPECT_EQ(f.cameras[0].depth_m.type(), CV_32F);
    ASSERT_EQ(f.ranges.size(), 2u);
    EXPECT_EQ(f.ranges[0].ranges_m.size(), 181u);
    EXPECT_EQ(f.ranges[1].ranges_m.size(), 8u);
    // Inside a 10 x 8 m room nearly every beam of an 8 m laser hits a wall.
    int returns = 0;
    for (size_t b = 0; b < f.ranges[0].ranges_m.size(); ++b) {
      EXPECT_LE(f.ranges[0].ranges_m[b], 8.0);
      returns += !f.ranges[0].no_return[b];
    }
    EXPECT_GT(returns, 160);
    ASSERT_TRUE(f.odometry && f.true_odometry);
    if (i > 0) {
      travelled += std::hypot(f.vehicle.x_m - last.x_m, f.vehicle.y_m - last.y_m);
      odometry += f.true_odometry->translation_m;
    }
    // The camera's ground truth sits on the robot, 0.65 m up.
    EXPECT_NEAR(f.cameras[0].pose.z_m - f.vehicle.z_m, 0.65, 0.05);
    EXPECT_NEAR(std::hypot(f.cameras[0].pose.x_m - f.vehicle.x_m, f.cameras[0].pose.y_m - f.vehicle.y_m), 0.05, 0.02);
    last = f.vehicle;
  }
  EXPECT_GT(travelled, 1.0);  // it drove
  EXPECT_NEAR(odometry, travelled, 0.02 * travelled + 0.01);
}

TEST(Simulation, SameSeedSameBytesOtherSeedDiffers) {
  Simulation a(Config(5)), b(Config(5)), c(Config(6));
  bool differs = false;
  for (int i = 0; i < 60; ++i) {
    const SensorFrame fa = a.Next(), fb = b.Next(), fc = c.Next();
    ASSERT_EQ(fa.vehicle.x_m, fb.vehicle.x_m);
    ASSERT_EQ(fa.vehicle.yaw_rad, fb.vehicle.yaw_rad);
    ASSERT_EQ(cv::norm(fa.cameras[0].bgr, fb.cameras[0].bgr, cv::NORM_INF), 0);
    ASSERT_EQ(std::memcmp(fa.cameras[0].depth_m.data, fb.cameras[0].depth_m.data,
                          fa.cameras[0].depth_m.total() * sizeof(float)), 0);
    ASSERT_EQ(fa.ranges[0].ranges_m, fb.ranges[0].ranges_m);
    ASSERT_EQ(fa.odometry->rotation_rad, fb.odometry->rotation_rad);
    differs |= fa.odometry->translation_m != fc.odometry->translation_m ||
               cv::norm(fa.cameras[0].bgr, fc.cameras[0].bgr, cv::NORM_INF) > 0;
  }
  EXPECT_TRUE(differs);
}

TEST(Simulation, LightsOffIsDarkAndComesBack) {
  SimulationConfig cfg = Config();
  cfg.events = {MakeEvent("lights_off", 1.0, 2.0)};
  Simulation sim(cfg);
  for (int i = 0; i < 30; ++i) {
    const SensorFrame f = sim.Next();
    const double mean = MeanIntensity(f.cameras[0].bgr);
    if (f.time_s >= 1.0 && f.time_s < 2.0 - 1e-9) {
      EXPECT_FALSE(f.lights_on);
      EXPECT_LT(mean, 2.0) << f.time_s;
      ASSERT_EQ(f.active_events.size(), 1u);
      // Range sensors do not care about light.
      EXPECT_FALSE(f.ranges[0].no_return[90]);
    } else {
      EXPECT_TRUE(f.lights_on);
      EXPECT_GT(mean, 30.0) << f.time_s;
    }
  }
}

TEST(Simulation, ScriptedFaultsAndSilentSensors) {
  SimulationConfig cfg = Config();
  cfg.events = {MakeEvent("frame_fault", 0.5, 1.0, 1.0, "snow"),
                MakeEvent("silent", 1.0, 1.5, 0, "laser")};
  Simulation sim(cfg);
  for (int i = 0; i < 20; ++i) {
    const SensorFrame f = sim.Next();
    const bool snow = f.time_s >= 0.5 - 1e-9 && f.time_s < 1.0 - 1e-9;
    const bool silent = f.time_s >= 1.0 - 1e-9 && f.time_s < 1.5 - 1e-9;
    EXPECT_EQ(f.cameras[0].fault, snow ? FrameFault::kSnow : FrameFault::kNone) << f.time_s;
    EXPECT_EQ(f.ranges[0].silent, silent) << f.time_s;
    EXPECT_EQ(f.ranges[0].ranges_m.empty(), silent);
  }
  cfg.events = {MakeEvent("frame_fault", 0, 1, 1.0, "melted")};
  EXPECT_THROW(Simulation{cfg}, SimError);
  cfg.events = {MakeEvent("earthquake", 0, 1)};
  EXPECT_THROW(Simulation{cfg}, SimError);
}

TEST(Simulation, RadioLinkDropsFramesAtItsRate) {
  SimulationConfig cfg = Config();
  cfg.cameras[0].radio_link = true;
  cfg.cameras[0].depth = false;
  cfg.laser.reset();
  cfg.sonar.reset();
  RadioLinkConfig link;
  link.drop_good = 0.25;
  link.degrade_good = 0;
  link.enter_bad_clear = link.enter_bad_blocked = 0;  // stays in the good state
  cfg.radio = link;
  Simulation sim(cfg);
  int dropped = 0;
  const int n = 300;
  for (int i = 0; i < n; ++i) {
    const SensorFrame f = sim.Next();
    const bool d = f.cameras[0].fault == FrameFault::kDropped;
    dropped += d;
    EXPECT_EQ(f.cameras[0].bgr.empty(), d);
  }
  EXPECT_NEAR(double(dropped) / n, 0.25, 0.06);
}

TEST(Simulation, BadConfigIsAClearError) {
  SimulationConfig cfg = Config();
  cfg.cameras[0].name = "periscope";
  try {
    Simulation sim(cfg);
    FAIL();
  } catch (const SimError& e) {
    EXPECT_NE(std::string(e.what()).find("periscope"), std::string::npos) << e.what();
  }
  cfg = Config();
  cfg.world_mjcf = "<mujoco><worldbody><geom type='box'/></worldbody>";
  EXPECT_THROW(Simulation{cfg}, SimError);
}

}  // namespace
}  // namespace ratsim::sim
