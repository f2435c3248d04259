// Route-following drivers for the vehicles in vehicles.h, and wheel odometry. Drivers read the
// vehicle's state from the World, compute controls from it and the RoutePlan, and act only by
// writing their actuators' d->ctrl; the physics does the rest.
//
//   RoutePlan plan(Route(waypoints, {true, 5.0}), variation, seed);
//   World w = World::FromString(EmbedVehicle(world_mjcf, QuadrotorMjcf({}, start_pose)));
//   QuadrotorDriver driver(w, plan);
//   for (...) { driver.Update(w); w.Step(); }   // driver.status(): lap, cross-track error
#pragma once

#include <array>
#include <cstdint>
#include <random>

#include "ratsim/sim/route.h"
#include "ratsim/sim/vehicles.h"
#include "ratsim/sim/world.h"

namespace ratsim::sim {

struct TrackingStatus {
  double distance_m = 0;          // plan parameter of the nearest point on the varied path
  long lap = 0;
  double cross_track_m = 0;       // horizontal, signed: positive = left of the path
  double altitude_error_m = 0;    // z minus the path's z (aerial)
  double heading_error_rad = 0;   // vehicle yaw minus the path's (or commanded) yaw
  double speed_m_per_s = 0;       // horizontal speed of the vehicle
  bool following = false;         // false while a quadrotor takes off
};

class Driver {
 public:
  virtual ~Driver() = default;
  // Computes and writes controls if a control period has passed since the last update (every
  // call when the period is 0); otherwise the previous controls stay in d->ctrl.
  void Update(World& world);
  // Status as of the last control update.
  const TrackingStatus& status() const { return status_; }
  const RoutePlan& plan() const { return plan_; }
  // Ground truth of the vehicle's root body (see BodyState for the one-step lag of xpos).
  FrameState State(const World& world) const { return BodyState(world, body_id_); }
  int body_id() const { return body_id_; }

 protected:
  Driver(const World& world, const std::string& root_body, RoutePlan plan, double period_s);
  virtual void Compute(World& world, double dt_s) = 0;
  // Ramps the along-path speed towards target at +-max_accel.
  double RampSpeed(double target, double max_accel, double dt_s);

  RoutePlan plan_;
  TrackingStatus status_;
  int body_id_;
  double hint_m_ = 0;       // last projection: keeps the search on the current stretch
  double speed_cmd_ = 0;

 private:
  double period_s_;
  double last_update_s_ = -1;
};

// --- Quadrotor: position -> attitude -> body rates -> torques, mixed into rotor thrusts -------
struct QuadrotorDriverParams {
  double speed_m_per_s = 3.0;
  double max_accel_m_per_s2 = 1.0;     // along-path speed ramp
  double climb_speed_m_per_s = 1.0;    // take-off
  double position_gain_per_s = 1.2;    // cross-track / altitude error -> velocity
  double velocity_gain_per_s = 3.0;    // velocity error -> acceleration
  double attitude_gain_per_s = 8.0;    // roll/pitch error -> rate
  double yaw_gain_per_s = 2.5;
  double rate_gain_per_s = 25.0;       // rate error -> angular acceleration
  double max_tilt_rad = 0.6;
  double max_rate_rad_per_s = 4.0;
  double curvature_preview_s = 0.15;   // feed-forward looks ahead by the attitude loop's lag
  double search_window_m = 10;
  double control_period_s = 0;         // 0: every step (500 Hz at 2 ms)
};

// Takes off vertically over the route's start to the route's altitude there, then follows the
// plan at speed_m_per_s * speed factor with yaw = path direction + heading jitter.
class QuadrotorDriver : public Driver {
 public:
  QuadrotorDriver(const World& world, RoutePlan plan, QuadrotorSpec spec = {},
                  QuadrotorDriverParams params = {});
  // Last commanded rotor thrusts (N), before actuator dynamics.
  const std::array<double, 4>& thrust_cmd_n() const { return thrust_; }

 protected:
  void Compute(World& world, double dt_s) override;

 private:
  QuadrotorSpec spec_;
  QuadrotorDriverParams p_;
  int qpos_adr_, dof_adr_;
  std::array<int, 4> actuator_{};
  std::array<double, 16> mix_inverse_{};  // [T, tau_x, tau_y, tau_z] -> rotor thrusts
  std::array<double, 4> thrust_{};
};

// --- Ground vehicles: path tracking with curvature feed-forward ------------------------------
// Commanded path curvature k = k_path(ahead) - lateral_gain * e_y - heading_gain * sin(e_yaw):
// along the path this gives e'' + heading_gain e' + lateral_gain e = 0 (per metre travelled),
// so the gains set a damped settling distance independent of speed; unlike pure pursuit it does
// not cut corners, because the path's own curvature is fed forward.
struct DiffDriveDriverParams {
  double speed_m_per_s = 0.5;
  double max_accel_m_per_s2 = 0.5;
  double lateral_gain_per_m2 = 16;   // settling length about 0.3 m
  double heading_gain_per_m = 6.4;
  double preview_m = 0.02;
  double max_curvature_per_m = 10;
  double search_window_m = 2;
  double control_period_s = 0.01;
};

class DiffDriveDriver : public Driver {
 public:
  DiffDriveDriver(const World& world, RoutePlan plan, DiffDriveSpec spec = {},
                  DiffDriveDriverParams params = {});
  // Current wheel joint angles (rad, positive = rolling forward).
  std::array<double, 2> WheelAngles(const World& world) const;

 protected:
  void Compute(World& world, double dt_s) override;

 private:
  DiffDriveSpec spec_;
  DiffDriveDriverParams p_;
  int qpos_adr_, dof_adr_, left_qpos_, right_qpos_, left_act_, right_act_;
};

struct CarDriverParams {
  double speed_m_per_s = 10.0;
  double max_accel_m_per_s2 = 2.0;  // also the braking rate
  // Drivers slow down for corners: the speed keeps v^2 |curvature| within this, braking in time
  // for the corners ahead (<= 0: corners at cruise speed, 1.7 g at 10 m/s around a 6 m corner).
  double max_lateral_accel_m_per_s2 = 2.5;
  double lateral_gain_per_m2 = 1.0 / 16;  // settling length about 5 m
  double heading_gain_per_m = 0.45;
  double preview_s = 0.3;                 // curvature feed-forward look-ahead (steering lag)
  double max_steer_rad = 0.6;
  double max_steer_rate_rad_per_s = 0.8;
  double search_window_m = 20;
  double control_period_s = 0.01;
};

class CarDriver : public Driver {
 public:
  CarDriver(const World& world, RoutePlan plan, CarSpec spec = {}, CarDriverParams params = {});
  double steer_rad() const { return steer_rad_; }

 protected:
  void Compute(World& world, double dt_s) override;

 private:
  // The fastest speed (<= cruise) from which every corner within braking distance of distance_m
  // is still reached slowly enough for max_lateral_accel.
  double CornerSpeed(double distance_m, double cruise_m_per_s) const;

  CarSpec spec_;
  CarDriverParams p_;
  int x_qpos_, y_qpos_, yaw_qpos_, x_dof_, y_dof_, vx_act_, vy_act_, yaw_act_;
  double x0_m_, y0_m_, yaw0_rad_;
  double steer_rad_ = 0;
};

// --- Wheel odometry ---------------------------------------------------------------------------
struct OdometryStep {
  double translation_m = 0;  // along the arc travelled by the axle centre
  double rotation_rad = 0;   // heading change, positive = left
};

struct WheelOdometryOptions {
  int ticks_per_rev = 0;                    // 0: exact angles; else encoders quantise them
  double wheel_distance_noise_fraction = 0;  // std dev of each wheel's distance, relative
  std::uint64_t seed = 0;
};

// Differential-drive odometry from wheel angles: exact kinematics (each step an arc), noise
// only if asked for.
class WheelOdometry {
 public:
  WheelOdometry(double wheel_radius_m, double axle_track_m, WheelOdometryOptions options = {});
  // First call only records the angles and returns zero motion.
  OdometryStep Update(double left_angle_rad, double right_angle_rad);
  void ResetPose(double x_m, double y_m, double yaw_rad);
  double x_m() const { return x_m_; }
  double y_m() const { return y_m_; }
  double yaw_rad() const { return yaw_rad_; }
  double distance_m() const { return distance_m_; }

 private:
  double Quantise(double angle) const;
  double r_, b_;
  WheelOdometryOptions opt_;
  std::mt19937_64 rng_;
  bool started_ = false;
  double left_ = 0, right_ = 0;
  double x_m_ = 0, y_m_ = 0, yaw_rad_ = 0, distance_m_ = 0;
};

}  // namespace ratsim::sim
