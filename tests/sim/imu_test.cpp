// The IMU of the frame stream: exact specific force and angular velocity at the vehicle's "imu"
// site, sampled at its own rate between frames, plus seeded white noise and bias random walks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "ratsim/geometry/angles.h"
#include "ratsim/sim/simulation.h"

namespace ratsim::sim {
namespace {

constexpr double kDt = 0.002;  // the worlds' physics step below

// A 10 x 8 m room on a 2 ms step, as in simulation_test.
constexpr char kRoom[] = R"(
<mujoco>
  <option timestep="0.002"/>
  <worldbody>
    <light name="ceiling" pos="0 0 3" dir="0 0 -1" diffuse="0.7 0.7 0.7"/>
    <geom name="floor" type="plane" size="30 30 0.1" rgba="0.5 0.45 0.4 1"/>
    <geom type="box" pos="5 0 1.5" size="0.1 4 1.5"/>
    <geom type="box" pos="-5 0 1.5" size="0.1 4 1.5"/>
  </worldbody>
</mujoco>)";

// No cameras or range sensors: the IMU alone, so that hundreds of frames per second are cheap.
SimulationConfig Config(VehicleKind vehicle, double imu_rate_hz, std::uint64_t seed = 1) {
  SimulationConfig c;
  c.world_mjcf = kRoom;
  c.world_name = "room.xml";
  c.vehicle = vehicle;
  c.route = {{-2.5, -2}, {2.5, -2}, {2.5, 2}, {-2.5, 2}};
  c.route_options.corner_radius_m = 0.8;
  c.seed = seed;
  c.frame_rate_hz = 10;
  c.imu_rate_hz = imu_rate_hz;
  if (vehicle == VehicleKind::kCar) c.speed_m_per_s = 2;
  return c;
}


// Hamilton product and the rotation of v by unit quaternion q (w, x, y, z).
std::array<double, 4> QuatMul(const std::array<double, 4>& a, const std::array<double, 4>& b) {
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
          a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
          a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
          a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}
std::array<double, 3> Rotate(const std::array<double, 4>& q, const std::array<double, 3>& v) {
  const auto r = QuatMul(QuatMul(q, {0, v[0], v[1], v[2]}), {q[0], -q[1], -q[2], -q[3]});
  return {r[1], r[2], r[3]};
}
std::array<double, 4> Quat(const TruthState& t) { return {t.qw, t.qx, t.qy, t.qz}; }

TEST(Imu, AtRestMeasuresGravityAndNoRotation) {
  // The car stands on planar joints (no contact): its acceleration is zero to rounding.
  SimulationConfig car = Config(VehicleKind::kCar, 200);
  car.speed_m_per_s = 1e-9;
  Simulation a(car);
  for (int i = 0; i < 10; ++i) {
    for (const ImuSample& s : a.Next().imu) {
      EXPECT_NEAR(s.true_accel_m_per_s2[0], 0, 1e-6);
      EXPECT_NEAR(s.true_accel_m_per_s2[1], 0, 1e-6);
      EXPECT_NEAR(s.true_accel_m_per_s2[2], 9.81, 1e-6);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(s.true_gyro_rad_per_s[k], 0, 1e-9);
    }
  }
  // The robot rests on soft contacts, slightly nose-down on its caster: the accelerometer sees
  // gravity in the tilted body axes, steady to the micrometre per second squared.
  SimulationConfig robot = Config(VehicleKind::kDiffDrive, 200);
  robot.speed_m_per_s = 1e-9;
  Simulation b(robot);
  b.AdvanceTo(1.0);
  b.Next();  // settling: its samples cover the first second
  int n = 0;
  for (int i = 0; i < 10; ++i) {
    const SensorFrame f = b.Next();
    auto q = Quat(f.vehicle);
    const auto gravity = Rotate({q[0], -q[1], -q[2], -q[3]}, {0, 0, 9.81});
    for (const ImuSample& s : f.imu) {
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(s.true_accel_m_per_s2[k], gravity[k], 1e-4);
        EXPECT_NEAR(s.true_gyro_rad_per_s[k], 0, 1e-5);
      }
      ++n;
    }
  }
  EXPECT_EQ(n, 200);
}

TEST(Imu, SampleCountAndTimesFollowTheRate) {
  // 250 Hz divides the 500 Hz physics: every sample on its nominal time, 25 per 10 Hz frame.
  {
    Simulation sim(Config(VehicleKind::kDiffDrive, 250));
    EXPECT_TRUE(sim.Next().imu.empty());  // frame 0 at t = 0: nothing before it
    long n = 0;
    for (int i = 1; i < 20; ++i) {
      const SensorFrame f = sim.Next();
      ASSERT_EQ(f.imu.size(), 25u) << i;
      for (const ImuSample& s : f.imu) EXPECT_NEAR(s.time_s, ++n / 250.0, 1e-9);
    }
  }
  // 200 Hz does not: each sample is the step nearest its nominal time, stamped with that
  // step's time; the samples of a frame lie in (previous frame, this frame].
  {
    SimulationConfig c = Config(VehicleKind::kDiffDrive, 200);
    c.frame_interval_jitter = 0.2;
    Simulation sim(c);
    double previous = sim.Next().time_s;
    long n = 0;
    for (int i = 1; i < 30; ++i) {
      if (i == 15) sim.AdvanceTo(sim.time_s() + 0.33);  // a gap: its samples go to the next frame
      const SensorFrame f = sim.Next();
      for (const ImuSample& s : f.imu) {
        EXPECT_LE(std::abs(s.time_s - ++n / 200.0), 0.5 * kDt + 1e-9);
        EXPECT_GT(s.time_s, previous);
        EXPECT_LE(s.time_s, f.time_s);
      }
      previous = f.time_s;
    }
    // Every nominal time up to half a step after the last frame has its sample.
    EXPECT_EQ(n, std::lround(std::floor((previous + 0.5 * kDt) * 200 + 1e-6)));
  }
}

TEST(Imu, GyroIntegratesToTheTrueRotation) {
  // At the physics rate each sample is the angular velocity MuJoCo integrated over the step
  // ending at its time, so composing them reproduces the attitude; the quadrotor turns in 3-D.
  SimulationConfig c = Config(VehicleKind::kQuadrotor, 500);
  c.frame_rate_hz = 500;
  Simulation sim(c);
  SensorFrame f = sim.Next();
  std::array<double, 4> q = Quat(f.vehicle);
  double worst = 0;
  for (int i = 0; i < 4000; ++i) {
    f = sim.Next();
    ASSERT_EQ(f.imu.size(), 1u);
    ASSERT_NEAR(f.imu[0].time_s, f.time_s, 1e-12);
    const auto& w = f.imu[0].true_gyro_rad_per_s;
    const double rate = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    if (rate > 0) {
      const double h = 0.5 * rate * kDt, s = std::sin(h) / rate;
      q = QuatMul(q, {std::cos(h), w[0] * s, w[1] * s, w[2] * s});
    }
    const auto truth = Quat(f.vehicle);
    const double dot = std::abs(q[0] * truth[0] + q[1] * truth[1] + q[2] * truth[2] + q[3] * truth[3]);
    worst = std::max(worst, 2 * std::acos(std::min(1.0, dot)));
  }
  EXPECT_LT(worst, 1e-6);

  // The robot at 200 Hz through the first corner (a quarter turn): the yaw rate summed over
  // the samples matches the change of the true heading.
  Simulation robot(Config(VehicleKind::kDiffDrive, 200));
  const double yaw0 = robot.Next().vehicle.yaw_rad();
  double integrated = 0, truth = 0, last = yaw0;
  for (int i = 0; i < 150; ++i) {
    const SensorFrame g = robot.Next();
    for (const ImuSample& s : g.imu) integrated += s.true_gyro_rad_per_s[2] / 200.0;
    truth += geometry::WrapAngle(g.vehicle.yaw_rad() - last);
    last = g.vehicle.yaw_rad();
  }
  EXPECT_GT(std::abs(truth), 1.2);  // it turned
  EXPECT_NEAR(integrated, truth, 2e-3);
}

TEST(Imu, AccelerometerIntegratesToTheTrueVelocity) {
  // Specific force rotated to the world plus gravity, summed over the steps, is the change of
  // the site's velocity, for every vehicle, to rounding. The "imu" sites sit at the body origins,
  // whose velocity over a step is the step's change of position (the integrator moves the
  // position with the new velocity).
  for (VehicleKind v : {VehicleKind::kQuadrotor, VehicleKind::kDiffDrive, VehicleKind::kCar}) {
    SimulationConfig c = Config(v, 500);
    c.frame_rate_hz = 500;
    Simulation sim(c);
    TruthState last = sim.Next().vehicle;
    std::array<double, 3> v_sum{};  // starts at rest
    double worst = 0, fastest = 0;
    for (int i = 0; i < 3000; ++i) {
      const SensorFrame f = sim.Next();
      ASSERT_EQ(f.imu.size(), 1u);
      const auto a = Rotate(Quat(f.vehicle), f.imu[0].true_accel_m_per_s2);
      for (int k = 0; k < 3; ++k) v_sum[k] += (a[k] + (k == 2 ? -9.81 : 0.0)) * kDt;
      const std::array<double, 3> v_true = {(f.vehicle.x_m - last.x_m) / kDt,
                                            (f.vehicle.y_m - last.y_m) / kDt,
                                            (f.vehicle.z_m - last.z_m) / kDt};
      for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(v_sum[k] - v_true[k]));
      fastest = std::max(fastest, std::hypot(v_true[0], v_true[1]));
      last = f.vehicle;
    }
    EXPECT_GT(fastest, 0.3) << int(v);  // it moved
    EXPECT_LT(worst, 1e-9) << int(v);
  }
}

TEST(Imu, NoiseFollowsTheConfiguredDensities) {
  // Standing car: the truth is exact, so measured - true is the noise alone.
  auto errors = [](const ImuNoiseConfig& noise, bool gyro) {
    SimulationConfig c = Config(VehicleKind::kCar, 400, 3);
    c.speed_m_per_s = 1e-9;
    c.imu_noise = noise;
    Simulation sim(c);
    std::vector<std::array<double, 3>> e;
    for (int i = 0; i < 100; ++i) {
      for (const ImuSample& s : sim.Next().imu) {
        const auto& m = gyro ? s.gyro_rad_per_s : s.accel_m_per_s2;
        const auto& t = gyro ? s.true_gyro_rad_per_s : s.true_accel_m_per_s2;
        e.push_back({m[0] - t[0], m[1] - t[1], m[2] - t[2]});
      }
    }
    return e;
  };
  auto stddev = [](const std::vector<double>& x) {
    double m = 0, v = 0;
    for (double a : x) m += a;
    m /= x.size();
    for (double a : x) v += (a - m) * (a - m);
    return std::sqrt(v / (x.size() - 1));
  };
  const double rate = 400;
  // White noise only: sigma = density * sqrt(rate).
  ImuNoiseConfig white;
  white.gyro_random_walk = white.accel_random_walk = 0;
  for (bool gyro : {true, false}) {
    const auto e = errors(white, gyro);
    ASSERT_GT(e.size(), 3900u);
    const double density = gyro ? white.gyro_noise_density : white.accel_noise_density;
    for (int k = 0; k < 3; ++k) {
      std::vector<double> x;
      for (const auto& a : e) x.push_back(a[k]);
      EXPECT_NEAR(stddev(x), density * std::sqrt(rate), 0.05 * density * std::sqrt(rate));
    }
  }
  // Bias random walk only: steps of sigma = random_walk / sqrt(rate), starting from zero.
  ImuNoiseConfig walk;
  walk.gyro_noise_density = walk.accel_noise_density = 0;
  for (bool gyro : {true, false}) {
    const auto e = errors(walk, gyro);
    const double rw = gyro ? walk.gyro_random_walk : walk.accel_random_walk;
    for (int k = 0; k < 3; ++k) {
      std::vector<double> steps = {e[0][k]};
      for (size_t i = 1; i < e.size(); ++i) steps.push_back(e[i][k] - e[i - 1][k]);
      EXPECT_NEAR(stddev(steps), rw / std::sqrt(rate), 0.05 * rw / std::sqrt(rate));
    }
  }
}

void ExpectSameImu(const std::vector<ImuSample>& a, const std::vector<ImuSample>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(std::memcmp(&a[i], &b[i], sizeof(ImuSample)), 0) << i;
  }
}

TEST(Imu, SameSeedSameBytesAndNoOtherDrawChanges) {
  SimulationConfig c = Config(VehicleKind::kDiffDrive, 200, 9);
  CameraSpec kinect;
  kinect.name = "kinect";
  kinect.width_px = 48;
  kinect.height_px = 36;
  kinect.depth = true;
  c.cameras = {kinect};
  c.laser = LaserConfig{};
  c.frame_interval_jitter = 0.2;
  SimulationConfig off = c;
  off.imu_rate_hz = 0;
  SimulationConfig other = c;
  other.seed = 10;
  Simulation a(c), b(c), without(off), different(other);
  bool differs = false;
  for (int i = 0; i < 30; ++i) {
    const SensorFrame fa = a.Next(), fb = b.Next(), fo = without.Next(), fd = different.Next();
    ExpectSameImu(fa.imu, fb.imu);
    EXPECT_TRUE(fo.imu.empty());
    // The IMU draws from an engine of its own: everything else is as without it, bit for bit.
    EXPECT_EQ(fa.time_s, fo.time_s);
    EXPECT_EQ(std::memcmp(&fa.vehicle, &fo.vehicle, sizeof(TruthState)), 0);
    EXPECT_EQ(fa.odometry->translation_m, fo.odometry->translation_m);
    EXPECT_EQ(fa.odometry->rotation_rad, fo.odometry->rotation_rad);
    EXPECT_EQ(fa.ranges[0].ranges_m, fo.ranges[0].ranges_m);
    EXPECT_EQ(cv::norm(fa.cameras[0].bgr, fo.cameras[0].bgr, cv::NORM_INF), 0);
    EXPECT_EQ(std::memcmp(fa.cameras[0].depth_m.data, fo.cameras[0].depth_m.data,
                          fa.cameras[0].depth_m.total() * sizeof(float)), 0);
    if (!fa.imu.empty() && !fd.imu.empty()) differs |= fa.imu[0].gyro_rad_per_s != fd.imu[0].gyro_rad_per_s;
  }
  EXPECT_TRUE(differs);
}

TEST(Imu, RateAbovePhysicsIsAnError) {
  try {
    Simulation sim(Config(VehicleKind::kDiffDrive, 1000));
    FAIL();
  } catch (const SimError& e) {
    EXPECT_NE(std::string(e.what()).find("imu_rate_hz"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Simulation(Config(VehicleKind::kDiffDrive, -1)), SimError);
}

}  // namespace
}  // namespace ratsim::sim
