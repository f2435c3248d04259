#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "ratsim/geometry/angles.h"
#include "ratsim/sim/controllers.h"
#include "ratsim/sim/route.h"
#include "ratsim/sim/vehicles.h"

namespace ratsim::sim {
namespace {

using geometry::kPi;

Route Rectangle(double w, double h, double r, double z = 0) {
  return Route({{0, 0, z}, {w, 0, z}, {w, h, z}, {0, h, z}}, {true, r});
}

Pose StartPose(const RoutePlan& plan) {
  const PathTarget t = plan.At(0);
  Pose p;
  p.x_m = t.sample.x_m;
  p.y_m = t.sample.y_m;
  p.yaw_rad = t.sample.heading_rad;
  return p;
}

struct Errors {
  double sum2 = 0, max = 0, alt_sum2 = 0, alt_max = 0, yaw_sum2 = 0;
  int n = 0;
  void Add(double e, double alt = 0, double yaw = 0) {
    sum2 += e * e;
    max = std::max(max, std::fabs(e));
    alt_sum2 += alt * alt;
    alt_max = std::max(alt_max, std::fabs(alt));
    yaw_sum2 += yaw * yaw;
    ++n;
  }
  double rms() const { return std::sqrt(sum2 / n); }
  double alt_rms() const { return std::sqrt(alt_sum2 / n); }
  double yaw_rms() const { return std::sqrt(yaw_sum2 / n); }
};

// Horizontal distance of (x, y) to the plan's path near `hint` (updated), and the path point.
double PathError(const RoutePlan& plan, double x, double y, double& hint, PathTarget& t) {
  hint = plan.Project(x, y, hint, 5);
  t = plan.At(hint);
  return -(x - t.sample.x_m) * std::sin(t.sample.heading_rad) +
         (y - t.sample.y_m) * std::cos(t.sample.heading_rad);
}

// --- Quadrotor --------------------------------------------------------------------------------

struct QuadRun {
  Errors err;
  double takeoff_s = -1, lap_s = 0;
};

QuadRun FlyOneLap(const RoutePlan& plan, QuadrotorDriverParams params = {}) {
  World w = World::FromString(
      EmbedVehicle(MinimalWorldMjcf(0.002), QuadrotorMjcf({}, StartPose(plan))), "quad.xml");
  QuadrotorDriver drv(w, plan, {}, params);
  const int root = mj_name2id(w.model(), mjOBJ_JOINT, "quadrotor_root");
  const double* pos = w.data()->qpos + w.model()->jnt_qposadr[root];
  QuadRun run;
  double hint = 0;
  const double len = plan.route().length_m();
  while (w.time_s() < 120) {
    drv.Update(w);
    w.Step();
    if (!drv.status().following) continue;
    if (run.takeoff_s < 0) run.takeoff_s = w.time_s();
    PathTarget t;
    const double e = PathError(plan, pos[0], pos[1], hint, t);
    const double yaw = std::atan2(2 * (pos[3] * pos[6] + pos[4] * pos[5]),
                                  1 - 2 * (pos[5] * pos[5] + pos[6] * pos[6]));
    run.err.Add(e, pos[2] - t.sample.z_m,
                std::remainder(yaw - t.sample.heading_rad - t.heading_jitter_rad, 2 * kPi));
    if (hint >= len) break;
  }
  run.lap_s = w.time_s() - run.takeoff_s;
  return run;
}

TEST(Quadrotor, TracksLoopAtThreeMetresPerSecond) {
  // 40 x 30 m loop, 5 m corner radius, climbing 2 m along one leg.
  const Route r({{0, 0, 5}, {40, 0, 5}, {40, 30, 7}, {0, 30, 5}}, {true, 5});
  const RoutePlan plan(r, {}, 1);
  const QuadRun run = FlyOneLap(plan);
  std::cout << "quadrotor: take-off " << run.takeoff_s << " s, lap " << run.lap_s
            << " s, cross-track rms " << run.err.rms() << " max " << run.err.max
            << " m, altitude rms " << run.err.alt_rms() << " max " << run.err.alt_max
            << " m, yaw rms " << run.err.yaw_rms() << " rad\n";
  ASSERT_GT(run.takeoff_s, 0) << "never took off";
  EXPECT_LT(run.takeoff_s, 10);
  EXPECT_NEAR(run.lap_s, r.length_m() / 3.0, 5.0);  // flew at about 3 m/s
  EXPECT_LT(run.err.rms(), 0.5);
  EXPECT_LT(run.err.max, 1.5);
  EXPECT_LT(run.err.alt_rms(), 0.3);
  EXPECT_LT(run.err.yaw_rms(), 0.1);  // yaw follows the path direction
}

TEST(Quadrotor, TracksVariedLap) {
  RouteVariation v;
  v.lateral_offset_max_m = 2;
  v.altitude_offset_max_m = 1;
  v.speed_factor_spread = 0.15;
  v.heading_jitter_max_rad = 0.15;
  v.correlation_length_m = 15;
  const RoutePlan plan(Rectangle(40, 30, 5, 5), v, 99);
  const QuadRun run = FlyOneLap(plan);
  std::cout << "quadrotor, varied: cross-track rms " << run.err.rms() << " max " << run.err.max
            << " m, altitude rms " << run.err.alt_rms() << " m, yaw rms " << run.err.yaw_rms()
            << " rad\n";
  EXPECT_LT(run.err.rms(), 0.5);
  EXPECT_LT(run.err.max, 1.5);
  EXPECT_LT(run.err.alt_rms(), 0.3);
  EXPECT_LT(run.err.yaw_rms(), 0.1);
}

TEST(Quadrotor, StopsAtTheEndOfAnOpenRoute) {
  const RoutePlan plan(Route({{0, 0, 3}, {20, 0, 3}, {20, 15, 4}}, {false, 4}), {}, 1);
  World w = World::FromString(
      EmbedVehicle(MinimalWorldMjcf(0.002), QuadrotorMjcf({}, StartPose(plan))));
  QuadrotorDriver drv(w, plan);
  while (w.time_s() < 30) {
    drv.Update(w);
    w.Step();
  }
  const double* pos = w.data()->qpos;
  const double* vel = w.data()->qvel;
  EXPECT_NEAR(pos[0], 20, 0.3);
  EXPECT_NEAR(pos[1], 15, 0.3);
  EXPECT_NEAR(pos[2], 4, 0.3);
  EXPECT_LT(std::hypot(vel[0], vel[1], vel[2]), 0.1);
}

// --- Differential drive -----------------------------------------------------------------------

struct DiffRun {
  Errors err;
  double lap_s = 0, true_length_m = 0, odo_length_m = 0, final_pos_error_m = 0,
         final_yaw_error_rad = 0;
};

DiffRun DriveOneLap(const RoutePlan& plan, DiffDriveDriverParams params = {}) {
  World w = World::FromString(
      EmbedVehicle(MinimalWorldMjcf(0.002), DiffDriveMjcf({}, StartPose(plan))), "robot.xml");
  const DiffDriveSpec spec;
  DiffDriveDriver drv(w, plan, spec, params);
  const Pose start = StartPose(plan);
  WheelOdometry odo(spec.wheel_radius_m, spec.axle_track_m);
  odo.ResetPose(start.x_m, start.y_m, start.yaw_rad);
  const double* pos = w.data()->qpos + w.model()->jnt_qposadr[mj_name2id(w.model(), mjOBJ_JOINT, "robot_root")];
  DiffRun run;
  double hint = 0, px = pos[0], py = pos[1];
  const double len = plan.route().length_m();
  auto angles = drv.WheelAngles(w);
  odo.Update(angles[0], angles[1]);
  while (w.time_s() < 120) {
    drv.Update(w);
    w.Step();
    angles = drv.WheelAngles(w);
    odo.Update(angles[0], angles[1]);
    run.true_length_m += std::hypot(pos[0] - px, pos[1] - py);
    px = pos[0];
    py = pos[1];
    PathTarget t;
    run.err.Add(PathError(plan, pos[0], pos[1], hint, t));
    if (hint >= len) break;
  }
  run.lap_s = w.time_s();
  run.odo_length_m = odo.distance_m();
  run.final_pos_error_m = std::hypot(odo.x_m() - pos[0], odo.y_m() - pos[1]);
  const double yaw = std::atan2(2 * (pos[3] * pos[6] + pos[4] * pos[5]),
                                1 - 2 * (pos[5] * pos[5] + pos[6] * pos[6]));
  run.final_yaw_error_rad = std::remainder(odo.yaw_rad() - yaw, 2 * kPi);
  return run;
}

TEST(DiffDrive, TracksLoopAtHalfMetrePerSecond) {
  const RoutePlan plan(Rectangle(4, 3, 0.5), {}, 1);
  const DiffRun run = DriveOneLap(plan);
  std::cout << "diff-drive: lap " << run.lap_s << " s, cross-track rms " << run.err.rms()
            << " max " << run.err.max << " m\n";
  EXPECT_NEAR(run.lap_s, plan.route().length_m() / 0.5, 3.0);
  EXPECT_LT(run.err.rms(), 0.1);
  EXPECT_LT(run.err.max, 0.25);
}

TEST(DiffDrive, TracksVariedLap) {
  RouteVariation v;
  v.lateral_offset_max_m = 0.3;
  v.speed_factor_spread = 0.2;
  v.correlation_length_m = 2;
  const RoutePlan plan(Rectangle(4, 3, 0.5), v, 5);
  const DiffRun run = DriveOneLap(plan);
  std::cout << "diff-drive, varied: cross-track rms " << run.err.rms() << " max " << run.err.max
            << " m\n";
  EXPECT_LT(run.err.rms(), 0.1);
}

TEST(WheelOdometry, IntegratesToTruePathOverALap) {
  const RoutePlan plan(Rectangle(4, 3, 0.5), {}, 1);
  const DiffRun run = DriveOneLap(plan);
  std::cout << "odometry: true path " << run.true_length_m << " m, odometry " << run.odo_length_m
            << " m, final position error " << run.final_pos_error_m << " m, yaw error "
            << run.final_yaw_error_rad << " rad\n";
  EXPECT_NEAR(run.odo_length_m / run.true_length_m, 1.0, 0.02);
  EXPECT_LT(run.final_pos_error_m, 0.01 * run.true_length_m);
  EXPECT_LT(std::fabs(run.final_yaw_error_rad), 0.03);
}

TEST(WheelOdometry, ExactKinematics) {
  const double r = 0.1, b = 0.4;
  WheelOdometry odo(r, b);
  odo.Update(0, 0);
  // Equal wheel turns: straight 1 m.
  OdometryStep s = odo.Update(10, 10);
  EXPECT_DOUBLE_EQ(s.translation_m, 1.0);
  EXPECT_DOUBLE_EQ(s.rotation_rad, 0.0);
  EXPECT_NEAR(odo.x_m(), 1.0, 1e-12);
  // Opposite turns: rotation on the spot by (dr - dl) / b.
  s = odo.Update(10 - 1, 10 + 1);
  EXPECT_NEAR(s.translation_m, 0.0, 1e-12);
  EXPECT_NEAR(s.rotation_rad, 0.2 / 0.4, 1e-12);
  EXPECT_NEAR(odo.x_m(), 1.0, 1e-12);
  // A quarter circle of radius 1 m in one step lands exactly at (R, R) from the start of the turn.
  WheelOdometry q(r, b);
  q.Update(0, 0);
  const double arc = kPi / 2;  // radius 1, angle pi/2
  q.Update(arc * (1 - b / 2) / r, arc * (1 + b / 2) / r);
  EXPECT_NEAR(q.x_m(), 1.0, 1e-12);
  EXPECT_NEAR(q.y_m(), 1.0, 1e-12);
  EXPECT_NEAR(q.yaw_rad(), kPi / 2, 1e-12);
  // Encoders: 100 ticks per turn quantise the angle down.
  WheelOdometry e(r, b, {100, 0, 0});
  e.Update(0, 0);
  s = e.Update(2 * kPi * 0.0149, 2 * kPi * 0.0149);
  EXPECT_NEAR(s.translation_m, r * 2 * kPi * 0.01, 1e-12);
  // Noise is seeded.
  WheelOdometry n1(r, b, {0, 0.05, 3}), n2(r, b, {0, 0.05, 3});
  n1.Update(0, 0);
  n2.Update(0, 0);
  EXPECT_EQ(n1.Update(5, 6).translation_m, n2.Update(5, 6).translation_m);
}

// --- Car --------------------------------------------------------------------------------------

struct CarRun {
  Errors err;
  double lap_s = 0, max_speed = 0;
  double max_lateral_accel = 0;  // |speed x yaw rate|
};

CarRun DriveCarOneLap(const RoutePlan& plan, CarDriverParams params = {}) {
  World w = World::FromString(
      EmbedVehicle(MinimalWorldMjcf(0.002, 300), CarMjcf({}, StartPose(plan))), "car.xml");
  CarDriver drv(w, plan, {}, params);
  CarRun run;
  double hint = 0;
  const double len = plan.route().length_m();
  const int body = w.BodyId("car");
  while (w.time_s() < 120) {
    drv.Update(w);
    w.Step();
    RefreshKinematics(w);
    const FrameState s = BodyState(w, body);
    const double speed =
        std::hypot(s.linear_velocity_world_m_per_s[0], s.linear_velocity_world_m_per_s[1]);
    run.max_speed = std::max(run.max_speed, speed);
    run.max_lateral_accel =
        std::max(run.max_lateral_accel, std::abs(speed * s.angular_velocity_local_rad_per_s[2]));
    PathTarget t;
    run.err.Add(PathError(plan, s.pose.x_m, s.pose.y_m, hint, t));
    if (hint >= len) break;
  }
  run.lap_s = w.time_s();
  return run;
}

// Tracking at speed: corners at cruise speed (no cornering limit), the hardest case.
TEST(Car, TracksBlockAtTenMetresPerSecond) {
  const RoutePlan plan(Rectangle(120, 80, 15), {}, 1);
  CarDriverParams p;
  p.max_lateral_accel_m_per_s2 = 0;
  const CarRun run = DriveCarOneLap(plan, p);
  std::cout << "car: lap " << run.lap_s << " s, cross-track rms " << run.err.rms() << " max "
            << run.err.max << " m, top speed " << run.max_speed << " m/s\n";
  EXPECT_NEAR(run.lap_s, plan.route().length_m() / 10 + 2.5, 3.0);  // 10 m/s after a 5 s ramp
  EXPECT_NEAR(run.max_speed, 10, 0.1);
  EXPECT_LT(run.err.rms(), 0.5);
  EXPECT_LT(run.err.max, 1.5);
}

TEST(Car, TracksVariedLapAtFifteenMetresPerSecond) {
  RouteVariation v;
  v.lateral_offset_max_m = 1.0;  // within a lane
  v.speed_factor_spread = 0.1;
  v.correlation_length_m = 40;
  const RoutePlan plan(Rectangle(120, 80, 15), v, 21);
  CarDriverParams p;
  p.speed_m_per_s = 15;
  p.max_lateral_accel_m_per_s2 = 0;
  const CarRun run = DriveCarOneLap(plan, p);
  std::cout << "car, varied, 15 m/s: cross-track rms " << run.err.rms() << " max " << run.err.max
            << " m, top speed " << run.max_speed << " m/s\n";
  EXPECT_GT(run.max_speed, 15);
  EXPECT_LT(run.err.rms(), 0.5);
  EXPECT_LT(run.err.max, 1.5);
}

// A driver slows down for corners: around 6 m corners (the suburb's) the car keeps its lateral
// acceleration near the limit instead of taking them at cruise speed (1.7 g at 10 m/s), and still
// reaches cruise speed on the straights.
TEST(Car, SlowsForCornersToItsLateralAccelerationLimit) {
  const RoutePlan plan(Rectangle(120, 80, 6), {}, 1);
  CarDriverParams p;
  p.max_lateral_accel_m_per_s2 = 2.5;
  const CarRun limited = DriveCarOneLap(plan, p);
  p.max_lateral_accel_m_per_s2 = 0;
  const CarRun unlimited = DriveCarOneLap(plan, p);
  std::cout << "car, 6 m corners: lateral accel max " << limited.max_lateral_accel << " m/s^2 ("
            << unlimited.max_lateral_accel << " without the limit), lap " << limited.lap_s
            << " s (" << unlimited.lap_s << " s)\n";
  EXPECT_GT(unlimited.max_lateral_accel, 12);
  EXPECT_LT(limited.max_lateral_accel, 2.5 * 1.25);  // steering transients on corner entry
  EXPECT_NEAR(limited.max_speed, 10, 0.1);
  // Four corners, each entered at sqrt(2.5 * 6) = 3.9 m/s after braking at 2 m/s^2.
  EXPECT_GT(limited.lap_s, unlimited.lap_s + 8);
  EXPECT_LT(limited.err.rms(), 0.5);
  EXPECT_LT(limited.err.max, 1.5);
}

// --- Vehicles: models, state, determinism ------------------------------------------------------

TEST(VehicleMjcf, ModelsLoadWithNamedMountsAndOwnGeomGroup) {
  struct Case {
    VehicleMjcf v;
    std::vector<std::string> sites, cameras;
  };
  const std::vector<Case> cases = {
      {QuadrotorMjcf(), {"camera_front", "camera_back", "imu", "rotor0"}, {"camera_front", "camera_back"}},
      {DiffDriveMjcf(), {"laser", "kinect", "sonar_ring", "imu"}, {"kinect"}},
      {CarMjcf(), {"windshield_camera", "imu"}, {"windshield_camera"}},
  };
  for (const Case& c : cases) {
    World w = World::FromString(EmbedVehicle(MinimalWorldMjcf(), c.v), c.v.root_body + ".xml");
    const int root = w.BodyId(c.v.root_body);
    for (const auto& s : c.sites) EXPECT_GE(w.SiteId(s), 0);
    for (const auto& s : c.cameras) EXPECT_GE(w.CameraId(s), 0);
    const mjModel* m = w.model();
    for (int g = 0; g < m->ngeom; ++g) {
      const bool own = m->body_rootid[m->geom_bodyid[g]] == root;
      EXPECT_EQ(m->geom_group[g] == kVehicleGeomGroup, own) << c.v.root_body << " geom " << g;
    }
    EXPECT_TRUE(TakeMujocoWarnings().empty());
  }
}

TEST(VehicleMjcf, CamerasLookAlongTheirSites) {
  QuadrotorSpec spec;
  spec.camera_pitch_down_rad = 0.3;
  Pose spawn;
  spawn.yaw_rad = 0.7;
  World w = World::FromString(EmbedVehicle(MinimalWorldMjcf(), QuadrotorMjcf(spec, spawn)));
  for (const char* name : {"camera_front", "camera_back"}) {
    const FrameState site = SiteState(w, w.SiteId(name));
    const double* cam = w.data()->cam_xmat + 9 * w.CameraId(name);
    // Camera looks along its -z; that is the site's +x.
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(-cam[3 * i + 2], site.world_from_frame[3 * i], 1e-9);
    EXPECT_NEAR(site.pose.pitch_rad, 0.3, 1e-9);  // looking down
  }
  EXPECT_NEAR(SiteState(w, w.SiteId("camera_front")).pose.yaw_rad, 0.7, 1e-9);
  EXPECT_NEAR(SiteState(w, w.SiteId("camera_back")).pose.yaw_rad, 0.7 - kPi, 1e-9);
}

TEST(VehicleMjcf, StateMatchesJointsAfterRefresh) {
  Pose spawn;
  spawn.x_m = 3;
  spawn.y_m = -2;
  spawn.yaw_rad = 1.0;
  World w = World::FromString(EmbedVehicle(MinimalWorldMjcf(), CarMjcf({}, spawn)));
  mjData* d = w.data();
  d->ctrl[w.ActuatorId("car_vx")] = 2.0;
  d->ctrl[w.ActuatorId("car_yaw_rate")] = 0.5;
  for (int i = 0; i < 500; ++i) w.Step();
  RefreshKinematics(w);
  const FrameState s = BodyState(w, w.BodyId("car"));
  EXPECT_NEAR(s.pose.x_m, 3 + d->qpos[0], 1e-9);
  EXPECT_NEAR(s.pose.y_m, -2 + d->qpos[1], 1e-9);
  EXPECT_NEAR(s.pose.yaw_rad, 1.0 + d->qpos[2], 1e-9);
  EXPECT_NEAR(s.linear_velocity_world_m_per_s[0], d->qvel[0], 1e-9);
  EXPECT_NEAR(s.angular_velocity_local_rad_per_s[2], d->qvel[2], 1e-9);
  EXPECT_NEAR(s.linear_velocity_world_m_per_s[0], 2.0, 0.01);  // servo reached its command
  EXPECT_NEAR(s.angular_velocity_local_rad_per_s[2], 0.5, 0.01);
  // The windshield camera moves with the body: its velocity includes the yaw rate's share.
  const FrameState cam = SiteState(w, w.SiteId("windshield_camera"));
  EXPECT_NEAR(cam.pose.yaw_rad, s.pose.yaw_rad, 1e-9);
  const double yaw = s.pose.yaw_rad, vx = d->qvel[0], vy = d->qvel[1], w_z = d->qvel[2];
  EXPECT_NEAR(cam.linear_velocity_local_m_per_s[0], std::cos(yaw) * vx + std::sin(yaw) * vy, 1e-9);
  EXPECT_NEAR(cam.linear_velocity_local_m_per_s[1],
              -std::sin(yaw) * vx + std::cos(yaw) * vy + w_z * 0.55 * 2.7, 1e-9);
}

TEST(VehicleMjcf, BodyVelocityIsOfTheBodyFrame) {
  // The robot's centre of mass is off its origin and its principal axes of inertia are turned
  // away from its body axes: the state must still be the origin's velocity in body axes, which
  // for a free joint is qvel itself (world linear, body angular).
  World w = World::FromString(EmbedVehicle(MinimalWorldMjcf(), DiffDriveMjcf()));
  mjData* d = w.data();
  d->ctrl[w.ActuatorId("left_wheel_motor")] = 2.0;
  d->ctrl[w.ActuatorId("right_wheel_motor")] = 6.0;
  for (int i = 0; i < 1000; ++i) w.Step();
  RefreshKinematics(w);
  const FrameState s = BodyState(w, w.BodyId("robot"));
  const double* v = d->qvel + w.model()->jnt_dofadr[w.model()->body_jntadr[w.BodyId("robot")]];
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(s.linear_velocity_world_m_per_s[k], v[k], 1e-9) << k;
    EXPECT_NEAR(s.angular_velocity_local_rad_per_s[k], v[3 + k], 1e-9) << k;
  }
  EXPECT_GT(s.angular_velocity_local_rad_per_s[2], 0.5);  // turning left, about body z
}

TEST(VehicleMjcf, EmbedNeedsWorldbody) {
  EXPECT_THROW(EmbedVehicle("<mujoco></mujoco>", CarMjcf()), SimError);
  const std::string s = EmbedVehicle(MinimalWorldMjcf(), CarMjcf());
  EXPECT_NE(s.find("<actuator>"), std::string::npos);
  EXPECT_LT(s.find("name=\"car\""), s.find("</worldbody>"));
}

std::vector<double> SimulateDiffDrive(std::uint64_t seed, int steps) {
  RouteVariation v;
  v.lateral_offset_max_m = 0.3;
  v.speed_factor_spread = 0.2;
  v.correlation_length_m = 1;
  const RoutePlan plan(Rectangle(4, 3, 0.5), v, seed);
  World w = World::FromString(
      EmbedVehicle(MinimalWorldMjcf(0.002), DiffDriveMjcf({}, StartPose(plan))));
  DiffDriveDriver drv(w, plan);
  for (int i = 0; i < steps; ++i) {
    drv.Update(w);
    w.Step();
  }
  return {w.data()->qpos, w.data()->qpos + w.model()->nq};
}

std::vector<double> SimulateQuadrotor(std::uint64_t seed, int steps) {
  RouteVariation v;
  v.lateral_offset_max_m = 2;
  v.altitude_offset_max_m = 1;
  v.speed_factor_spread = 0.2;
  v.heading_jitter_max_rad = 0.2;
  v.correlation_length_m = 3;
  const RoutePlan plan(Rectangle(40, 30, 5, 3), v, seed);
  World w = World::FromString(
      EmbedVehicle(MinimalWorldMjcf(0.002), QuadrotorMjcf({}, StartPose(plan))));
  QuadrotorDriver drv(w, plan);
  for (int i = 0; i < steps; ++i) {
    drv.Update(w);
    w.Step();
  }
  return {w.data()->qpos, w.data()->qpos + w.model()->nq};
}

TEST(VehicleDeterminism, QuadrotorSameSeedSameTrajectory) {
  const auto a = SimulateQuadrotor(5, 5000), b = SimulateQuadrotor(5, 5000),
             c = SimulateQuadrotor(6, 5000);
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]) << i;
  double diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff = std::max(diff, std::fabs(a[i] - c[i]));
  EXPECT_GT(diff, 1e-3);
}

TEST(VehicleDeterminism, SameSeedSameTrajectoryDifferentSeedDiffers) {
  const auto a = SimulateDiffDrive(17, 3000), b = SimulateDiffDrive(17, 3000),
             c = SimulateDiffDrive(18, 3000);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]) << i;  // bit-equal
  double diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff = std::max(diff, std::fabs(a[i] - c[i]));
  EXPECT_GT(diff, 1e-3);
}

}  // namespace
}  // namespace ratsim::sim
