#include "ratsim/sim/simulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include <opencv2/imgproc.hpp>

#include "ratsim/geometry/angles.h"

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
  e.kind = EventKindByName(kind);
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
    ASSERT_EQ(fa.vehicle.yaw_rad(), fb.vehicle.yaw_rad());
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
  EXPECT_THROW(MakeEvent("earthquake", 0, 1), SimError);  // no such EventKind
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

// --- Stream description ------------------------------------------------------------------------

// Glowing balls (flat colour, easy to find) over a grey floor, for projecting with intrinsics.
constexpr char kBalls[] = R"(
<mujoco>
  <option timestep="0.002"/>
  <asset>
    <material name="red" rgba="1 0 0 1" emission="1"/>
    <material name="blue" rgba="0 0 1 1" emission="1"/>
    <material name="green" rgba="0 1 0 1" emission="1"/>
  </asset>
  <worldbody>
    <light name="sun" directional="true" pos="0 0 10" dir="0 0 -1" diffuse="0.4 0.4 0.4"/>
    <geom name="floor" type="plane" size="30 30 0.1" rgba="0.4 0.4 0.4 1"/>
    <geom name="red" type="sphere" pos="3 0.6 1.0" size="0.08" material="red"/>
    <geom name="blue" type="sphere" pos="4 -1.1 0.45" size="0.1" material="blue"/>
    <geom name="green" type="sphere" pos="0.9 1.6 0.3" size="0.04" material="green"/>
  </worldbody>
</mujoco>)";

// Centroid (OpenCV pixel coordinates) of the pixels of one strong colour channel.
cv::Point2d Blob(const cv::Mat& bgr, int channel) {
  std::vector<cv::Mat> ch;
  cv::split(bgr, ch);
  cv::Mat others = cv::max(ch[(channel + 1) % 3], ch[(channel + 2) % 3]);
  cv::Mat mask = (ch[channel] > 120) & (others < 60);
  const cv::Moments m = cv::moments(mask, true);
  if (m.m00 < 3) return {-1, -1};
  return {m.m10 / m.m00, m.m01 / m.m00};
}

// A world point in OpenCV camera axes (x right, y down, z along the view) of a camera pose.
std::array<double, 3> InCamera(const TruthState& cam, const std::array<double, 3>& p) {
  const double d[3] = {p[0] - cam.x_m, p[1] - cam.y_m, p[2] - cam.z_m};
  const double w = cam.qw, x = cam.qx, y = cam.qy, z = cam.qz;
  // Rows of the world-from-camera rotation's transpose: camera axes in world coordinates.
  const double r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)},
                          {2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)},
                          {2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)}};
  double c[3];
  for (int i = 0; i < 3; ++i) c[i] = r[i][0] * d[0] + r[i][1] * d[1] + r[i][2] * d[2];
  return {-c[1], -c[2], c[0]};  // forward / left / up -> right / down / forward
}

cv::Point2d Project(const CameraInfo& info, const std::array<double, 3>& p) {
  if (info.model == "pinhole") {
    return {info.fx_px * p[0] / p[2] + info.cx_px, info.fy_px * p[1] / p[2] + info.cy_px};
  }
  const double r = std::hypot(p[0], p[1]), theta = std::atan2(r, p[2]);
  return {info.cx_px + info.fx_px * theta * p[0] / r, info.cy_px + info.fy_px * theta * p[1] / r};
}

TEST(StreamInfo, DescribesSensorsRatesAndProvenance) {
  SimulationConfig c = Config(7);
  c.imu_rate_hz = 200;
  c.cameras[0].fovy_deg = 43;
  Simulation sim(c);
  const StreamInfo s = sim.stream_info();
  EXPECT_EQ(s.world, "room.xml");
  EXPECT_EQ(s.vehicle, "diff_drive");
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.frame_rate_hz, 10);
  EXPECT_EQ(s.imu_rate_hz, 200);
  ASSERT_EQ(s.cameras.size(), 1u);
  const CameraInfo& k = s.cameras[0];
  EXPECT_EQ(k.name, "kinect");
  EXPECT_EQ(k.model, "pinhole");
  EXPECT_EQ(k.width_px, 80);
  EXPECT_EQ(k.height_px, 60);
  EXPECT_NEAR(k.fov_deg, 43, 1e-6);
  EXPECT_NEAR(k.fy_px, 30 / std::tan(21.5 * geometry::kPi / 180), 1e-6);
  EXPECT_EQ(k.fx_px, k.fy_px);
  EXPECT_EQ(k.cx_px, 39.5);
  EXPECT_EQ(k.cy_px, 29.5);
  EXPECT_TRUE(k.depth);
  EXPECT_EQ(k.depth_min_m, 0.5);
  EXPECT_EQ(k.depth_max_m, 4.5);
  ASSERT_EQ(s.ranges.size(), 2u);
  const SensorFrame f = sim.Next();
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(s.ranges[i].name, f.ranges[i].name);
    EXPECT_EQ(s.ranges[i].angles_rad, f.ranges[i].angles_rad);
    EXPECT_EQ(s.ranges[i].max_range_m, f.ranges[i].max_range_m);
  }
  EXPECT_EQ(s.ranges[0].angles_rad.size(), 181u);
  EXPECT_EQ(s.ranges[1].angles_rad.size(), 8u);
}

TEST(StreamInfo, IntrinsicsProjectWhereTheRendererDraws) {
  // The robot's kinect (pinhole) and the quadrotor's front camera (170 deg fisheye) look at
  // three balls; each ball's centre projected with the stream's intrinsics lands on its image.
  for (bool fisheye : {false, true}) {
    SimulationConfig c;
    c.world_mjcf = kBalls;
    c.world_name = "balls.xml";
    c.vehicle = fisheye ? VehicleKind::kQuadrotor : VehicleKind::kDiffDrive;
    c.route = {{0, 0}, {10, 0}};
    c.route_options.closed = false;
    CameraSpec cam;
    cam.name = fisheye ? "camera_front" : "kinect";
    cam.width_px = fisheye ? 240 : 320;
    cam.height_px = fisheye ? 200 : 240;
    cam.fovy_deg = fisheye ? 0 : 45;
    cam.fisheye = fisheye;
    cam.noise.read_noise_sigma = 0;
    c.cameras = {cam};
    Simulation sim(c);
    const CameraInfo info = sim.stream_info().cameras[0];
    EXPECT_EQ(info.model, fisheye ? "equidistant" : "pinhole");
    const SensorFrame f = sim.Next();  // t = 0: standing at the start
    const std::array<std::array<double, 3>, 3> balls = {{{3, 0.6, 1.0}, {4, -1.1, 0.45}, {0.9, 1.6, 0.3}}};
    int seen = 0;
    for (int b = 0; b < 3; ++b) {
      const auto p = InCamera(f.cameras[0].pose, balls[b]);
      const cv::Point2d expected = Project(info, p);
      const bool inside = p[2] > 0 && expected.x > 2 && expected.y > 2 &&
                          expected.x < info.width_px - 3 && expected.y < info.height_px - 3;
      const int channel[3] = {2, 0, 1};  // red, blue, green in BGR
      const cv::Point2d found = Blob(f.cameras[0].bgr, channel[b]);
      if (!inside) continue;
      ++seen;
      EXPECT_NEAR(found.x, expected.x, 0.35) << cam.name << " ball " << b;
      EXPECT_NEAR(found.y, expected.y, 0.35) << cam.name << " ball " << b;
    }
    EXPECT_EQ(seen, fisheye ? 3 : 2) << cam.name;  // the green one is 63 deg off the axis
  }
}

TEST(StreamInfo, FisheyeIntrinsicsInvertTheRigsPixelRays) {
  SimulationConfig c;
  c.world_mjcf = kBalls;
  c.vehicle = VehicleKind::kQuadrotor;
  c.route = {{0, 0}, {10, 0}};
  c.route_options.closed = false;
  CameraSpec cam;
  cam.name = "camera_back";
  cam.width_px = 200;
  cam.height_px = 150;
  cam.fisheye = true;
  cam.fisheye_fov_deg = 150;
  c.cameras = {cam};
  Simulation sim(c);
  const CameraInfo info = sim.stream_info().cameras[0];
  EXPECT_NEAR(info.fov_deg, 150, 1e-12);
  const FisheyeRig rig(FisheyeModel{200, 150, 150, 0});
  for (double u : {0.0, 17.0, 99.5, 150.25, 199.0}) {
    for (double v : {0.0, 40.0, 74.5, 149.0}) {
      std::array<double, 3> d;  // x right, y up, z forward; the rig's pixel centres at +0.5
      if (!rig.PixelRay(u + 0.5, v + 0.5, &d)) continue;
      const cv::Point2d p = Project(info, {d[0], -d[1], d[2]});
      if (std::hypot(d[0], d[1]) < 1e-12) {
        EXPECT_NEAR(u, info.cx_px, 1e-9);
        EXPECT_NEAR(v, info.cy_px, 1e-9);
        continue;
      }
      EXPECT_NEAR(p.x, u, 1e-9);
      EXPECT_NEAR(p.y, v, 1e-9);
    }
  }
}

}  // namespace
}  // namespace ratsim::sim

namespace ratsim::sim {
namespace {

// Cameras rendered on threads of their own give the frames a single thread gives: the renders do
// not draw random numbers, and noise and faults are applied in camera order afterwards.
TEST(Simulation, RenderThreadsLeaveTheFramesAsTheyAre) {
  auto config = [](int threads) {
    SimulationConfig c;
    c.world_mjcf = kBalls;
    c.vehicle = VehicleKind::kQuadrotor;
    c.route = {{0, 0}, {10, 0}};
    c.route_options.closed = false;
    c.seed = 11;
    c.frame_rate_hz = 12;
    c.frame_interval_jitter = 0.2;
    CameraSpec front;
    front.name = "camera_front";
    front.width_px = 96;
    front.height_px = 80;
    front.fisheye = true;
    front.depth = true;
    CameraSpec back = front;
    back.name = "camera_back";
    back.fisheye = false;
    c.cameras = {front, back, front};  // three cameras over two threads: lanes wrap around
    c.events.push_back(MakeEvent("frame_fault", 0, 1e9, 0.3, "noise_bands"));
    c.render_threads = threads;
    return c;
  };
  Simulation one(config(1)), two(config(2)), many(config(8));
  for (int i = 0; i < 15; ++i) {
    const SensorFrame a = one.Next(), b = two.Next(), c = many.Next();
    ASSERT_EQ(a.cameras.size(), 3u);
    for (size_t k = 0; k < a.cameras.size(); ++k) {
      for (const SensorFrame* other : {&b, &c}) {
        const CameraSample& x = a.cameras[k];
        const CameraSample& y = other->cameras[k];
        ASSERT_EQ(x.fault, y.fault);
        ASSERT_EQ(x.bgr.size(), y.bgr.size());
        ASSERT_EQ(cv::norm(x.bgr, y.bgr, cv::NORM_INF), 0) << "frame " << i << " camera " << k;
        ASSERT_EQ(std::memcmp(x.depth_m.data, y.depth_m.data, x.depth_m.total() * sizeof(float)), 0);
      }
    }
  }
  EXPECT_THROW(Simulation(config(0)), SimError);
}

}  // namespace
}  // namespace ratsim::sim
