// Rigid transforms for dataset export and import: rotation matrices, quaternions, and the change
// between ratsim's camera axes (x forward, y left, z up) and the optical axes the datasets use
// (x right, y down, z forward).
#pragma once

#include <array>
#include <cmath>

#include "ratsim/sim/sensor_frame.h"

namespace ratsim::dataset {

using Vec3 = std::array<double, 3>;
using Mat3 = std::array<Vec3, 3>;  // row-major: m[row][col]

struct Quat {
  double w = 1, x = 0, y = 0, z = 0;
};

// Maps points from frame B to frame A (A_from_B): p_A = R p_B + t.
struct Rigid {
  Mat3 R{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  Vec3 t{0, 0, 0};
};

inline Mat3 Identity3() { return {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}; }

inline Mat3 Mul(const Mat3& a, const Mat3& b) {
  Mat3 m{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) m[i][j] += a[i][k] * b[k][j];
  return m;
}

inline Vec3 Apply(const Mat3& a, const Vec3& v) {
  Vec3 r{};
  for (int i = 0; i < 3; ++i) r[i] = a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2];
  return r;
}

inline Mat3 Transpose(const Mat3& a) {
  Mat3 m{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m[i][j] = a[j][i];
  return m;
}

inline Mat3 FromQuat(Quat q) {
  const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  q.w /= n, q.x /= n, q.y /= n, q.z /= n;
  return {{{1 - 2 * (q.y * q.y + q.z * q.z), 2 * (q.x * q.y - q.w * q.z), 2 * (q.x * q.z + q.w * q.y)},
           {2 * (q.x * q.y + q.w * q.z), 1 - 2 * (q.x * q.x + q.z * q.z), 2 * (q.y * q.z - q.w * q.x)},
           {2 * (q.x * q.z - q.w * q.y), 2 * (q.y * q.z + q.w * q.x), 1 - 2 * (q.x * q.x + q.y * q.y)}}};
}

// Unit quaternion of a rotation matrix (Shepperd's method: the largest of w, x, y, z first, for
// accuracy near 180 deg), with w >= 0 so the same rotation always gives the same numbers.
inline Quat ToQuat(const Mat3& m) {
  const double tr = m[0][0] + m[1][1] + m[2][2];
  Quat q;
  if (tr >= m[0][0] && tr >= m[1][1] && tr >= m[2][2]) {
    const double s = 2 * std::sqrt(1 + tr);
    q = {s / 4, (m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s};
  } else if (m[0][0] >= m[1][1] && m[0][0] >= m[2][2]) {
    const double s = 2 * std::sqrt(1 + m[0][0] - m[1][1] - m[2][2]);
    q = {(m[2][1] - m[1][2]) / s, s / 4, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s};
  } else if (m[1][1] >= m[2][2]) {
    const double s = 2 * std::sqrt(1 + m[1][1] - m[0][0] - m[2][2]);
    q = {(m[0][2] - m[2][0]) / s, (m[0][1] + m[1][0]) / s, s / 4, (m[1][2] + m[2][1]) / s};
  } else {
    const double s = 2 * std::sqrt(1 + m[2][2] - m[0][0] - m[1][1]);
    q = {(m[1][0] - m[0][1]) / s, (m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, s / 4};
  }
  const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  const double sign = q.w < 0 ? -1 : 1;
  return {sign * q.w / n, sign * q.x / n, sign * q.y / n, sign * q.z / n};
}

inline Rigid Compose(const Rigid& a, const Rigid& b) {  // a_from_b * b_from_c
  Rigid r;
  r.R = Mul(a.R, b.R);
  const Vec3 bt = Apply(a.R, b.t);
  for (int i = 0; i < 3; ++i) r.t[i] = bt[i] + a.t[i];
  return r;
}

inline Rigid Inverse(const Rigid& a) {
  Rigid r;
  r.R = Transpose(a.R);
  const Vec3 t = Apply(r.R, a.t);
  for (int i = 0; i < 3; ++i) r.t[i] = -t[i];
  return r;
}

// World-from-frame transform of a truth state (its quaternion; the Euler angles are redundant).
inline Rigid FromTruth(const sim::TruthState& s) {
  return {FromQuat({s.qw, s.qx, s.qy, s.qz}), {s.x_m, s.y_m, s.z_m}};
}

// ratsim camera axes from optical axes: optical x (right) = -y, optical y (down) = -z, optical
// z (viewing direction) = +x. Columns are the optical axes in ratsim's camera frame.
inline Mat3 CameraFromOptical() { return {{{0, 0, 1}, {-1, 0, 0}, {0, -1, 0}}}; }

// World-from-optical pose of a camera whose truth is given in ratsim's camera axes.
inline Rigid OpticalPose(const sim::TruthState& camera) {
  Rigid r = FromTruth(camera);
  r.R = Mul(r.R, CameraFromOptical());
  return r;
}

// A sensor mount rounded to 1e-12 (m, or unit-matrix entries): the products of truth poses leave
// 1e-16 residues on exact mounts (2.2e-16 for a zero, 0.05000000000000004 for 0.05).
inline Rigid CleanMount(Rigid T) {
  const auto clean = [](double v) { return std::round(v * 1e12) / 1e12 + 0.0; };
  for (auto& row : T.R)
    for (double& v : row) v = clean(v);
  for (double& v : T.t) v = clean(v);
  return T;
}

}  // namespace ratsim::dataset
