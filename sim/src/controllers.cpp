#include "ratsim/sim/controllers.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ratsim/geometry/angles.h"
#include "ratsim/geometry/rotation.h"
#include "ratsim/sim/seeded_random.h"

namespace ratsim::sim {
namespace {

using geometry::kPi;
constexpr double kGravity = 9.81;

double YawOfQuat(const double* q) {  // MuJoCo order w, x, y, z
  return geometry::YawOfQuaternion(geometry::Quaternion(q[0], q[1], q[2], q[3]));
}

int JointQpos(const World& w, const std::string& joint) {
  const int id = mj_name2id(w.model(), mjOBJ_JOINT, joint.c_str());
  if (id < 0) throw SimError(w.source() + ": no joint named '" + joint + "'");
  return w.model()->jnt_qposadr[id];
}

int JointDof(const World& w, const std::string& joint) {
  const int id = mj_name2id(w.model(), mjOBJ_JOINT, joint.c_str());
  if (id < 0) throw SimError(w.source() + ": no joint named '" + joint + "'");
  return w.model()->jnt_dofadr[id];
}

// Signed lateral and heading errors of a planar pose against a path point.
void PlanarErrors(const PathTarget& t, double x, double y, double yaw, double& e_y, double& e_yaw) {
  const double h = t.sample.heading_rad;
  e_y = -(x - t.sample.x_m) * std::sin(h) + (y - t.sample.y_m) * std::cos(h);
  e_yaw = geometry::WrapAngle(yaw - h);
}

// Solves the 4x4 system a x = b (Gauss-Jordan, partial pivoting), a row-major.
std::array<double, 16> Inverse4(std::array<double, 16> a) {
  std::array<double, 16> inv{};
  for (int i = 0; i < 4; ++i) inv[5 * i] = 1;
  for (int c = 0; c < 4; ++c) {
    int piv = c;
    for (int r = c + 1; r < 4; ++r)
      if (std::fabs(a[4 * r + c]) > std::fabs(a[4 * piv + c])) piv = r;
    if (std::fabs(a[4 * piv + c]) < 1e-12) throw std::invalid_argument("singular rotor layout");
    for (int k = 0; k < 4; ++k) {
      std::swap(a[4 * c + k], a[4 * piv + k]);
      std::swap(inv[4 * c + k], inv[4 * piv + k]);
    }
    const double d = a[4 * c + c];
    for (int k = 0; k < 4; ++k) {
      a[4 * c + k] /= d;
      inv[4 * c + k] /= d;
    }
    for (int r = 0; r < 4; ++r) {
      if (r == c) continue;
      const double f = a[4 * r + c];
      for (int k = 0; k < 4; ++k) {
        a[4 * r + k] -= f * a[4 * c + k];
        inv[4 * r + k] -= f * inv[4 * c + k];
      }
    }
  }
  return inv;
}

}  // namespace

// --- Driver ---------------------------------------------------------------------------------

Driver::Driver(const World& world, const std::string& root_body, RoutePlan plan, double period_s)
    : plan_(std::move(plan)), body_id_(world.BodyId(root_body)), period_s_(period_s) {}

void Driver::Update(World& world) {
  const double t = world.time_s();
  // Half a step of slack so a period that is a multiple of the step is not missed by rounding.
  if (last_update_s_ >= 0 && t < last_update_s_ + period_s_ - 0.5 * world.timestep_s()) return;
  const double dt = last_update_s_ < 0 ? std::max(period_s_, world.timestep_s())
                                       : t - last_update_s_;
  last_update_s_ = t;
  Compute(world, dt);
}

double Driver::RampSpeed(double target, double max_accel, double dt) {
  const double step = max_accel * dt;
  speed_cmd_ = std::clamp(target, speed_cmd_ - step, speed_cmd_ + step);
  return speed_cmd_;
}

// --- Quadrotor ------------------------------------------------------------------------------

QuadrotorDriver::QuadrotorDriver(const World& world, RoutePlan plan, QuadrotorSpec spec,
                                 QuadrotorDriverParams params)
    : Driver(world, "quadrotor", std::move(plan), params.control_period_s),
      spec_(spec),
      p_(params),
      qpos_adr_(JointQpos(world, "quadrotor_root")),
      dof_adr_(JointDof(world, "quadrotor_root")) {
  std::array<double, 16> mix{};  // rows: thrust, roll torque, pitch torque, yaw torque
  for (int i = 0; i < 4; ++i) {
    actuator_[i] = world.ActuatorId("thrust" + std::to_string(i));
    const auto r = QuadrotorRotor(spec_, i);
    mix[i] = 1;
    mix[4 + i] = r[1];
    mix[8 + i] = -r[0];
    mix[12 + i] = r[2] * spec_.yaw_torque_per_thrust_m;
  }
  mix_inverse_ = Inverse4(mix);
}

void QuadrotorDriver::Compute(World& world, double dt) {
  const mjData* d = world.data();
  const double* pos = d->qpos + qpos_adr_;
  const double* quat = pos + 3;
  const double* vel = d->qvel + dof_adr_;   // world-frame linear velocity
  const double* omega = vel + 3;            // body-frame angular velocity (free joint)
  double rot[9];
  mju_quat2Mat(rot, quat);

  const PathTarget start = plan_.At(0);
  double v_des[3], a_ff[3] = {0, 0, 0}, yaw_des, yaw_rate_ff = 0;
  status_.lap = 0;
  if (!status_.following) {
    // Take-off: climb over the start point, heading along the route.
    const double e[3] = {start.sample.x_m - pos[0], start.sample.y_m - pos[1],
                         start.sample.z_m - pos[2]};
    for (int i = 0; i < 2; ++i) v_des[i] = std::clamp(p_.position_gain_per_s * e[i], -1.0, 1.0);
    v_des[2] = std::clamp(p_.position_gain_per_s * e[2], -p_.climb_speed_m_per_s,
                          p_.climb_speed_m_per_s);
    yaw_des = start.sample.heading_rad + start.heading_jitter_rad;
    status_.distance_m = 0;
    status_.cross_track_m = std::hypot(e[0], e[1]);
    status_.altitude_error_m = -e[2];
    if (std::fabs(e[2]) < 0.15 && std::hypot(e[0], e[1]) < 0.3 &&
        std::hypot(vel[0], vel[1], vel[2]) < 0.3) {
      status_.following = true;
      hint_m_ = 0;
    }
  } else {
    hint_m_ = plan_.Project(pos[0], pos[1], hint_m_, p_.search_window_m);
    const PathTarget ref = plan_.At(hint_m_);
    double target = p_.speed_m_per_s * ref.speed_factor;
    if (!plan_.route().closed()) {  // brake to a hover at the end of an open route
      const double left = std::max(0.0, plan_.route().length_m() - hint_m_);
      target = std::min(target, std::sqrt(2 * p_.max_accel_m_per_s2 * left));
    }
    const double speed = RampSpeed(target, p_.max_accel_m_per_s2, dt);
    const double h = ref.sample.heading_rad;
    double t[3] = {std::cos(h), std::sin(h), ref.sample.climb};
    const double tn = std::sqrt(1 + t[2] * t[2]);
    for (double& c : t) c /= tn;
    double e[3] = {ref.sample.x_m - pos[0], ref.sample.y_m - pos[1], ref.sample.z_m - pos[2]};
    const double along = e[0] * t[0] + e[1] * t[1] + e[2] * t[2];
    // Along-track error is the projection's business, except past the end of an open route,
    // where the end point becomes a position set-point.
    const bool past_end = !plan_.route().closed() && hint_m_ >= plan_.route().length_m() - 1e-6;
    if (!past_end) for (int i = 0; i < 3; ++i) e[i] -= along * t[i];
    double corr[3];
    for (int i = 0; i < 3; ++i) corr[i] = p_.position_gain_per_s * e[i];
    const double cn = std::sqrt(corr[0] * corr[0] + corr[1] * corr[1] + corr[2] * corr[2]);
    if (cn > 3.0) for (double& c : corr) c *= 3.0 / cn;
    for (int i = 0; i < 3; ++i) v_des[i] = speed * t[i] + corr[i];
    // Centripetal feed-forward from slightly ahead: the attitude loop needs time to tilt.
    const PathTarget ahead = plan_.At(hint_m_ + speed * p_.curvature_preview_s);
    const double ac = speed * speed * ahead.sample.curvature_per_m;
    a_ff[0] = -ac * std::sin(h);
    a_ff[1] = ac * std::cos(h);
    yaw_des = h + ref.heading_jitter_rad;
    yaw_rate_ff = speed * ref.sample.curvature_per_m;  // the path turns under the vehicle
    double ey, eyaw;
    PlanarErrors(ref, pos[0], pos[1], YawOfQuat(quat), ey, eyaw);
    status_.distance_m = hint_m_;
    status_.lap = ref.lap;
    status_.cross_track_m = ey;
    status_.altitude_error_m = pos[2] - ref.sample.z_m;
  }
  status_.speed_m_per_s = std::hypot(vel[0], vel[1]);
  status_.heading_error_rad = geometry::WrapAngle(YawOfQuat(quat) - yaw_des);

  // Acceleration command, tilt- and thrust-limited.
  double acc[3];
  for (int i = 0; i < 3; ++i) acc[i] = p_.velocity_gain_per_s * (v_des[i] - vel[i]) + a_ff[i];
  acc[2] = std::clamp(acc[2], -0.5 * kGravity, 0.8 * kGravity);
  const double ah = std::hypot(acc[0], acc[1]), ah_max = (acc[2] + kGravity) * std::tan(p_.max_tilt_rad);
  if (ah > ah_max) {
    acc[0] *= ah_max / ah;
    acc[1] *= ah_max / ah;
  }
  const double f[3] = {spec_.mass_kg * acc[0], spec_.mass_kg * acc[1],
                       spec_.mass_kg * (acc[2] + kGravity)};
  const double fn = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  // Desired attitude: body z along the thrust vector, body x as close to the yaw as possible.
  const double zb[3] = {f[0] / fn, f[1] / fn, f[2] / fn};
  const double xc[3] = {std::cos(yaw_des), std::sin(yaw_des), 0};
  double yb[3] = {zb[1] * xc[2] - zb[2] * xc[1], zb[2] * xc[0] - zb[0] * xc[2],
                  zb[0] * xc[1] - zb[1] * xc[0]};
  const double yn = std::sqrt(yb[0] * yb[0] + yb[1] * yb[1] + yb[2] * yb[2]);
  for (double& c : yb) c /= yn;
  const double xb[3] = {yb[1] * zb[2] - yb[2] * zb[1], yb[2] * zb[0] - yb[0] * zb[2],
                        yb[0] * zb[1] - yb[1] * zb[0]};
  double rd[9];  // row-major, columns xb, yb, zb
  for (int i = 0; i < 3; ++i) {
    rd[3 * i] = xb[i];
    rd[3 * i + 1] = yb[i];
    rd[3 * i + 2] = zb[i];
  }
  // Attitude error e_R = vee(Rd^T R - R^T Rd) / 2 (body frame), then rate and torque loops.
  double m1[9];  // Rd^T R
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      m1[3 * i + j] = 0;
      for (int k = 0; k < 3; ++k) m1[3 * i + j] += rd[3 * k + i] * rot[3 * k + j];
    }
  const double er[3] = {0.5 * (m1[7] - m1[5]), 0.5 * (m1[2] - m1[6]), 0.5 * (m1[3] - m1[1])};
  const double gains[3] = {p_.attitude_gain_per_s, p_.attitude_gain_per_s, p_.yaw_gain_per_s};
  const auto& inertia = spec_.inertia_kg_m2;
  double torque[3];
  for (int i = 0; i < 3; ++i) {
    const double ff = i == 2 ? yaw_rate_ff * rot[8] : 0.0;  // world z rate seen in body z
    const double rate_des =
        std::clamp(ff - gains[i] * er[i], -p_.max_rate_rad_per_s, p_.max_rate_rad_per_s);
    torque[i] = inertia[i] * p_.rate_gain_per_s * (rate_des - omega[i]);
  }
  // Gyroscopic term omega x J omega.
  torque[0] += (inertia[2] - inertia[1]) * omega[1] * omega[2];
  torque[1] += (inertia[0] - inertia[2]) * omega[2] * omega[0];
  torque[2] += (inertia[1] - inertia[0]) * omega[0] * omega[1];
  const double thrust = f[0] * rot[2] + f[1] * rot[5] + f[2] * rot[8];
  const double wrench[4] = {std::max(0.0, thrust), torque[0], torque[1], torque[2]};
  mjData* dw = world.data();
  for (int i = 0; i < 4; ++i) {
    double fi = 0;
    for (int k = 0; k < 4; ++k) fi += mix_inverse_[4 * i + k] * wrench[k];
    thrust_[i] = std::clamp(fi, 0.0, spec_.max_thrust_per_rotor_n);
    dw->ctrl[actuator_[i]] = thrust_[i];
  }
}

// --- Differential drive ---------------------------------------------------------------------

DiffDriveDriver::DiffDriveDriver(const World& world, RoutePlan plan, DiffDriveSpec spec,
                                 DiffDriveDriverParams params)
    : Driver(world, "robot", std::move(plan), params.control_period_s),
      spec_(spec),
      p_(params),
      qpos_adr_(JointQpos(world, "robot_root")),
      dof_adr_(JointDof(world, "robot_root")),
      left_qpos_(JointQpos(world, "left_wheel_joint")),
      right_qpos_(JointQpos(world, "right_wheel_joint")),
      left_act_(world.ActuatorId("left_wheel_motor")),
      right_act_(world.ActuatorId("right_wheel_motor")) {
  status_.following = true;
}

std::array<double, 2> DiffDriveDriver::WheelAngles(const World& world) const {
  return {world.data()->qpos[left_qpos_], world.data()->qpos[right_qpos_]};
}

void DiffDriveDriver::Compute(World& world, double dt) {
  const mjData* d = world.data();
  const double* pos = d->qpos + qpos_adr_;
  const double yaw = YawOfQuat(pos + 3);
  hint_m_ = plan_.Project(pos[0], pos[1], hint_m_, p_.search_window_m);
  const PathTarget ref = plan_.At(hint_m_);
  double ey, eyaw;
  PlanarErrors(ref, pos[0], pos[1], yaw, ey, eyaw);
  const bool at_end =
      !plan_.route().closed() && hint_m_ >= plan_.route().length_m() - 0.01;
  const double v = RampSpeed(at_end ? 0.0 : p_.speed_m_per_s * ref.speed_factor,
                             p_.max_accel_m_per_s2, dt);
  const PathTarget ahead = plan_.At(hint_m_ + p_.preview_m);
  const double k = std::clamp(ahead.sample.curvature_per_m - p_.lateral_gain_per_m2 * ey -
                                  p_.heading_gain_per_m * std::sin(eyaw),
                              -p_.max_curvature_per_m, p_.max_curvature_per_m);
  const double w = v * k;
  double wl = (v - 0.5 * w * spec_.axle_track_m) / spec_.wheel_radius_m;
  double wr = (v + 0.5 * w * spec_.axle_track_m) / spec_.wheel_radius_m;
  // Scale both wheels together so saturation keeps the curvature.
  const double peak = std::max(std::fabs(wl), std::fabs(wr));
  if (peak > spec_.max_wheel_speed_rad_per_s) {
    wl *= spec_.max_wheel_speed_rad_per_s / peak;
    wr *= spec_.max_wheel_speed_rad_per_s / peak;
  }
  mjData* dw = world.data();
  dw->ctrl[left_act_] = wl;
  dw->ctrl[right_act_] = wr;
  const double* vel = d->qvel + dof_adr_;
  status_.distance_m = hint_m_;
  status_.lap = ref.lap;
  status_.cross_track_m = ey;
  status_.heading_error_rad = eyaw;
  status_.speed_m_per_s = std::hypot(vel[0], vel[1]);
}

// --- Car ------------------------------------------------------------------------------------

CarDriver::CarDriver(const World& world, RoutePlan plan, CarSpec spec, CarDriverParams params)
    : Driver(world, "car", std::move(plan), params.control_period_s),
      spec_(spec),
      p_(params),
      x_qpos_(JointQpos(world, "car_x")),
      y_qpos_(JointQpos(world, "car_y")),
      yaw_qpos_(JointQpos(world, "car_yaw")),
      x_dof_(JointDof(world, "car_x")),
      y_dof_(JointDof(world, "car_y")),
      vx_act_(world.ActuatorId("car_vx")),
      vy_act_(world.ActuatorId("car_vy")),
      yaw_act_(world.ActuatorId("car_yaw_rate")) {
  const mjModel* m = world.model();
  x0_m_ = m->body_pos[3 * body_id_];
  y0_m_ = m->body_pos[3 * body_id_ + 1];
  yaw0_rad_ = YawOfQuat(m->body_quat + 4 * body_id_);
  status_.following = true;
}

void CarDriver::Compute(World& world, double dt) {
  mjData* d = world.data();
  // Slide axes are world x and y (see CarMjcf), so the pose follows from qpos directly.
  const double x = x0_m_ + d->qpos[x_qpos_], y = y0_m_ + d->qpos[y_qpos_];
  const double yaw = geometry::WrapAngle(yaw0_rad_ + d->qpos[yaw_qpos_]);
  hint_m_ = plan_.Project(x, y, hint_m_, p_.search_window_m);
  const PathTarget ref = plan_.At(hint_m_);
  double ey, eyaw;
  PlanarErrors(ref, x, y, yaw, ey, eyaw);
  const bool at_end = !plan_.route().closed() && hint_m_ >= plan_.route().length_m() - 0.05;
  const double cruise = at_end ? 0.0 : p_.speed_m_per_s * ref.speed_factor;
  const double v = RampSpeed(CornerSpeed(hint_m_, cruise), p_.max_accel_m_per_s2, dt);
  const PathTarget ahead = plan_.At(hint_m_ + std::max(v, 1.0) * p_.preview_s);
  const double k = ahead.sample.curvature_per_m - p_.lateral_gain_per_m2 * ey -
                   p_.heading_gain_per_m * std::sin(eyaw);
  const double steer_des =
      std::clamp(std::atan(spec_.wheelbase_m * k), -p_.max_steer_rad, p_.max_steer_rad);
  const double ds = p_.max_steer_rate_rad_per_s * dt;
  steer_rad_ = std::clamp(steer_des, steer_rad_ - ds, steer_rad_ + ds);
  // Kinematic bicycle about the rear axle: no side slip there.
  d->ctrl[vx_act_] = v * std::cos(yaw);
  d->ctrl[vy_act_] = v * std::sin(yaw);
  d->ctrl[yaw_act_] = v * std::tan(steer_rad_) / spec_.wheelbase_m;
  status_.distance_m = hint_m_;
  status_.lap = ref.lap;
  status_.cross_track_m = ey;
  status_.heading_error_rad = eyaw;
  status_.speed_m_per_s = std::hypot(d->qvel[x_dof_], d->qvel[y_dof_]);
}

double CarDriver::CornerSpeed(double distance_m, double cruise) const {
  if (!(p_.max_lateral_accel_m_per_s2 > 0) || !(cruise > 0)) return cruise;
  const double brake = p_.max_accel_m_per_s2;
  // Far enough to brake from cruise speed to a standstill, plus the steering preview.
  const double horizon_m = cruise * cruise / (2 * brake) + cruise * p_.preview_s + 1;
  const double end_m = plan_.route().closed() ? 1e300 : plan_.route().length_m();
  double v = cruise;
  for (double ds = 0; ds <= horizon_m && distance_m + ds <= end_m; ds += 0.5) {
    const double k = std::abs(plan_.At(distance_m + ds).sample.curvature_per_m);
    if (!(k > 0)) continue;
    const double corner = std::sqrt(p_.max_lateral_accel_m_per_s2 / k);
    v = std::min(v, std::sqrt(corner * corner + 2 * brake * ds));
  }
  return v;
}

// --- Wheel odometry -------------------------------------------------------------------------

WheelOdometry::WheelOdometry(double wheel_radius_m, double axle_track_m,
                             WheelOdometryOptions options)
    : r_(wheel_radius_m), b_(axle_track_m), opt_(options), rng_(options.seed) {
  if (!(r_ > 0) || !(b_ > 0)) throw std::invalid_argument("WheelOdometry: radius and track > 0");
}

double WheelOdometry::Quantise(double angle) const {
  if (opt_.ticks_per_rev <= 0) return angle;
  const double tick = 2 * kPi / opt_.ticks_per_rev;
  return std::floor(angle / tick) * tick;
}

OdometryStep WheelOdometry::Update(double left, double right) {
  left = Quantise(left);
  right = Quantise(right);
  OdometryStep step;
  if (!started_) {
    started_ = true;
    left_ = left;
    right_ = right;
    return step;
  }
  double dl = r_ * (left - left_), dr = r_ * (right - right_);
  left_ = left;
  right_ = right;
  if (opt_.wheel_distance_noise_fraction > 0) {
    dl *= 1 + opt_.wheel_distance_noise_fraction * Gaussian(rng_);
    dr *= 1 + opt_.wheel_distance_noise_fraction * Gaussian(rng_);
  }
  step.translation_m = 0.5 * (dl + dr);
  step.rotation_rad = (dr - dl) / b_;
  // Exact for an arc: chord length 2 R sin(dth/2) along the mean heading.
  const double half = 0.5 * step.rotation_rad;
  const double chord = std::fabs(half) < 1e-9 ? step.translation_m
                                              : step.translation_m * std::sin(half) / half;
  x_m_ += chord * std::cos(yaw_rad_ + half);
  y_m_ += chord * std::sin(yaw_rad_ + half);
  yaw_rad_ = geometry::WrapAngle(yaw_rad_ + step.rotation_rad);
  distance_m_ += std::fabs(step.translation_m);
  return step;
}

void WheelOdometry::ResetPose(double x, double y, double yaw) {
  x_m_ = x;
  y_m_ = y;
  yaw_rad_ = yaw;
  distance_m_ = 0;
}

}  // namespace ratsim::sim
