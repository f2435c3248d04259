// Rigid poses named by frames. A Pose3 `world_from_body` maps a point's coordinates in the body
// frame to the world frame: p_world = R p_body + t, so R's columns are the body axes in world
// axes and t is the body origin in the world. Names read right to left and compose when the
// inner frames match: Compose(world_from_body, body_from_camera) is world_from_camera.
// Pose2 is the planar case (x, y, heading). Conventions: docs/conventions.md.
#pragma once

#include <cmath>

#include "ratsim/geometry/angles.h"
#include "ratsim/geometry/rotation.h"

namespace ratsim::geometry {

struct Pose3 {
  Matrix3 R = Matrix3::Identity();
  Vector3 t = Vector3::Zero();
};

// a_from_b * b_from_c = a_from_c.
inline Pose3 Compose(const Pose3& a_from_b, const Pose3& b_from_c) {
  Pose3 r;
  r.R = Multiply(a_from_b.R, b_from_c.R);
  const Vector3 bt = Multiply(a_from_b.R, b_from_c.t);
  for (int i = 0; i < 3; ++i) r.t[i] = bt[i] + a_from_b.t[i];
  return r;
}

// a_from_b -> b_from_a.
inline Pose3 Inverse(const Pose3& a_from_b) {
  Pose3 r;
  r.R = a_from_b.R.transpose();
  const Vector3 t = Multiply(r.R, a_from_b.t);
  for (int i = 0; i < 3; ++i) r.t[i] = -t[i];
  return r;
}

// A point in frame b, in frame a.
inline Vector3 Apply(const Pose3& a_from_b, const Vector3& p_b) {
  const Vector3 r = Multiply(a_from_b.R, p_b);
  return {r[0] + a_from_b.t[0], r[1] + a_from_b.t[1], r[2] + a_from_b.t[2]};
}

inline Pose3 PoseFromQuaternion(const Quaternion& q, const Vector3& t) {
  return {RotationFromQuaternion(q), t};
}

// A planar pose lifted to 3-D: rotation about z by yaw_rad, origin at (x, y, z).
inline Pose3 PlanarPose3(double x_m, double y_m, double z_m, double yaw_rad) {
  return {RotationAboutZ(yaw_rad), Vector3{x_m, y_m, z_m}};
}

// Planar a_from_b: p_a = R(yaw) p_b + (x, y). yaw_rad in (-pi, pi] after Compose and Inverse.
struct Pose2 {
  double x_m = 0, y_m = 0, yaw_rad = 0;
};

inline Vector2 Apply(const Pose2& a_from_b, const Vector2& p_b) {
  const double c = std::cos(a_from_b.yaw_rad), s = std::sin(a_from_b.yaw_rad);
  return {a_from_b.x_m + c * p_b[0] - s * p_b[1], a_from_b.y_m + s * p_b[0] + c * p_b[1]};
}

inline Pose2 Compose(const Pose2& a_from_b, const Pose2& b_from_c) {
  const Vector2 t = Apply(a_from_b, Vector2{b_from_c.x_m, b_from_c.y_m});
  return {t[0], t[1], WrapAngle(a_from_b.yaw_rad + b_from_c.yaw_rad)};
}

inline Pose2 Inverse(const Pose2& a_from_b) {
  const double c = std::cos(a_from_b.yaw_rad), s = std::sin(a_from_b.yaw_rad);
  return {-(c * a_from_b.x_m + s * a_from_b.y_m), s * a_from_b.x_m - c * a_from_b.y_m,
          WrapAngle(-a_from_b.yaw_rad)};
}

}  // namespace ratsim::geometry
