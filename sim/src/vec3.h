// Small 3-vector helpers shared by the renderer's geometry (frustum culling, fisheye faces).
#pragma once

#include <array>
#include <cmath>

namespace ratsim::sim::detail {

using V3 = std::array<double, 3>;

inline double Dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline V3 Cross(const V3& a, const V3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double Norm(const V3& a) { return std::sqrt(Dot(a, a)); }
// a / |a|; the zero vector for a zero vector.
inline V3 Unit(const V3& a) {
  const double n = Norm(a);
  return n > 0 ? V3{a[0] / n, a[1] / n, a[2] / n} : V3{0, 0, 0};
}

}  // namespace ratsim::sim::detail
