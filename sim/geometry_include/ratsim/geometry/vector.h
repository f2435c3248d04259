// Vectors and 3x3 matrices on Eigen, with the products written out term by term in a fixed order
// rather than left to Eigen's expression templates: recordings, renders and exports depend on
// these numbers to the bit, and Eigen's reductions may sum in another order (other bits) from one
// version or vectorisation to the next. Use Eigen freely where bits do not reach a file.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>

namespace ratsim::geometry {

using Vector2 = Eigen::Vector2d;
using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;

// a * b, each entry summed k = 0, 1, 2 from +0 (so a sum of zero products is +0, never -0).
inline Matrix3 Multiply(const Matrix3& a, const Matrix3& b) {
  Matrix3 m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += a(i, k) * b(k, j);
      m(i, j) = s;
    }
  return m;
}

// a * v, each entry (a_i0 v_0 + a_i1 v_1) + a_i2 v_2.
inline Vector3 Multiply(const Matrix3& a, const Vector3& v) {
  Vector3 r;
  for (int i = 0; i < 3; ++i) r[i] = a(i, 0) * v[0] + a(i, 1) * v[1] + a(i, 2) * v[2];
  return r;
}

inline double Dot(const Vector3& a, const Vector3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
inline Vector3 Cross(const Vector3& a, const Vector3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double Norm(const Vector3& a) { return std::sqrt(Dot(a, a)); }
// a / |a|; the zero vector for a zero vector.
inline Vector3 Unit(const Vector3& a) {
  const double n = Norm(a);
  return n > 0 ? Vector3{a[0] / n, a[1] / n, a[2] / n} : Vector3{0, 0, 0};
}

// Bridges to the plain std::array<double, 3> of data structs (renderer views, sensor samples).
inline Vector3 ToVector3(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }
inline std::array<double, 3> ToArray(const Vector3& v) { return {v[0], v[1], v[2]}; }

}  // namespace ratsim::geometry
