// Rotations on Eigen: quaternions (w, x, y, z), rotation matrices and Z-Y-X Euler angles, with
// the arithmetic written out in a fixed order (see vector.h).
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "ratsim/geometry/vector.h"

namespace ratsim::geometry {

// Construct as Quaternion(w, x, y, z); Eigen stores x, y, z, w, so never rely on its memory order.
using Quaternion = Eigen::Quaterniond;

// Rotation matrix of a quaternion, normalised first (any non-zero quaternion).
inline Matrix3 RotationFromQuaternion(const Quaternion& q_in) {
  const double n = std::sqrt(q_in.w() * q_in.w() + q_in.x() * q_in.x() + q_in.y() * q_in.y() +
                             q_in.z() * q_in.z());
  const double w = q_in.w() / n, x = q_in.x() / n, y = q_in.y() / n, z = q_in.z() / n;
  Matrix3 m;
  m << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),  //
      2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),   //
      2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
  return m;
}

// Rotation matrix of a unit quaternion, not normalised again, with the products and sums in
// MuJoCo's order (mju_quat2Mat): a simulated body's xquat gives exactly its xmat, so angles
// derived from the stored quaternion equal those MuJoCo's matrix gives (tested bit for bit).
inline Matrix3 RotationFromUnitQuaternion(const Quaternion& q) {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  const double ww = w * w, wx = w * x, wy = w * y, wz = w * z;
  const double xx = x * x, xy = x * y, xz = x * z;
  const double yy = y * y, yz = y * z, zz = z * z;
  Matrix3 m;
  m << ww + xx - yy - zz, 2 * (xy - wz), 2 * (xz + wy),  //
      2 * (xy + wz), ww - xx + yy - zz, 2 * (yz - wx),   //
      2 * (xz - wy), 2 * (yz + wx), ww - xx - yy + zz;
  return m;
}

// Unit quaternion of a rotation matrix (Shepperd's method: the largest of w, x, y, z first, for
// accuracy near 180 deg), with w >= 0 so the same rotation always gives the same numbers.
inline Quaternion QuaternionFromRotation(const Matrix3& m) {
  const double tr = m(0, 0) + m(1, 1) + m(2, 2);
  double w, x, y, z;
  if (tr >= m(0, 0) && tr >= m(1, 1) && tr >= m(2, 2)) {
    const double s = 2 * std::sqrt(1 + tr);
    w = s / 4, x = (m(2, 1) - m(1, 2)) / s, y = (m(0, 2) - m(2, 0)) / s,
    z = (m(1, 0) - m(0, 1)) / s;
  } else if (m(0, 0) >= m(1, 1) && m(0, 0) >= m(2, 2)) {
    const double s = 2 * std::sqrt(1 + m(0, 0) - m(1, 1) - m(2, 2));
    w = (m(2, 1) - m(1, 2)) / s, x = s / 4, y = (m(0, 1) + m(1, 0)) / s,
    z = (m(0, 2) + m(2, 0)) / s;
  } else if (m(1, 1) >= m(2, 2)) {
    const double s = 2 * std::sqrt(1 + m(1, 1) - m(0, 0) - m(2, 2));
    w = (m(0, 2) - m(2, 0)) / s, x = (m(0, 1) + m(1, 0)) / s, y = s / 4,
    z = (m(1, 2) + m(2, 1)) / s;
  } else {
    const double s = 2 * std::sqrt(1 + m(2, 2) - m(0, 0) - m(1, 1));
    w = (m(1, 0) - m(0, 1)) / s, x = (m(0, 2) + m(2, 0)) / s, y = (m(1, 2) + m(2, 1)) / s,
    z = s / 4;
  }
  const double n = std::sqrt(w * w + x * x + y * y + z * z);
  const double sign = w < 0 ? -1 : 1;
  return Quaternion(sign * w / n, sign * x / n, sign * y / n, sign * z / n);
}

// Z-Y-X Euler angles (yaw about z, then pitch about the new y, then roll about the newest x):
// R = Rz(yaw) Ry(pitch) Rx(roll). Pitch in [-pi/2, pi/2], roll and yaw in [-pi, pi].
struct EulerZyx {
  double roll_rad = 0, pitch_rad = 0, yaw_rad = 0;
};
inline EulerZyx EulerFromRotation(const Matrix3& r) {
  EulerZyx e;
  e.yaw_rad = std::atan2(r(1, 0), r(0, 0));
  e.pitch_rad = std::asin(std::fmax(-1.0, std::fmin(1.0, -r(2, 0))));
  e.roll_rad = std::atan2(r(2, 1), r(2, 2));
  return e;
}

// Quaternion of Z-Y-X Euler angles (the half-angle product formula).
inline Quaternion QuaternionFromEuler(double roll_rad, double pitch_rad, double yaw_rad) {
  const double cr = std::cos(roll_rad / 2), sr = std::sin(roll_rad / 2);
  const double cp = std::cos(pitch_rad / 2), sp = std::sin(pitch_rad / 2);
  const double cy = std::cos(yaw_rad / 2), sy = std::sin(yaw_rad / 2);
  return Quaternion(cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                    cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy);
}

// Rotation matrix of Z-Y-X Euler angles, R = Rz(yaw) Ry(pitch) Rx(roll), from the angles' sines
// and cosines directly.
inline Matrix3 RotationFromEuler(double roll_rad, double pitch_rad, double yaw_rad) {
  const double cr = std::cos(roll_rad), sr = std::sin(roll_rad), cp = std::cos(pitch_rad),
               sp = std::sin(pitch_rad), cy = std::cos(yaw_rad), sy = std::sin(yaw_rad);
  Matrix3 m;
  m << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return m;
}

// Heading of a unit quaternion: the yaw of its Z-Y-X Euler angles, from the quaternion directly.
inline double YawOfQuaternion(const Quaternion& q) {
  return std::atan2(2 * (q.w() * q.z() + q.x() * q.y()), 1 - 2 * (q.y() * q.y() + q.z() * q.z()));
}

// Rotation by yaw_rad about +z.
inline Matrix3 RotationAboutZ(double yaw_rad) {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  Matrix3 m;
  m << c, -s, 0, s, c, 0, 0, 0, 1;
  return m;
}

}  // namespace ratsim::geometry
