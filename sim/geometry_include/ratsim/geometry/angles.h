// The one pi and the one angle wrap of sim, scenarios, tools, tests and bench (slam, which
// depends on nothing of ours, keeps its own copy of both in ratslam/angles.h: same value, same
// convention). Conventions: docs/conventions.md.
#pragma once

#include <cmath>

namespace ratsim::geometry {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kTwoPi = 2 * kPi;
inline constexpr double kRadPerDeg = kPi / 180;

// The angle equal to `a` modulo 2 pi in (-pi, pi]: +pi stays +pi, -pi becomes +pi.
// Exact: an angle already in range comes back unchanged, and for |a| < 4 pi one or two
// subtractions of 2 pi are exact (Sterbenz), so the result equals the fmod definition bit for
// bit; larger |a| (and NaN) take fmod. -2 pi gives -0, as fmod does.
inline double WrapAngle(double a) {
  if (a > -kPi && a <= kPi) return a;
  if (a > kPi && a < 2 * kTwoPi) {
    a -= kTwoPi;
    if (a > kPi) a -= kTwoPi;
    return a;
  }
  if (a <= -kPi && a > -2 * kTwoPi) {
    if (a == -kTwoPi) return -0.0;
    a += kTwoPi;
    if (a <= -kPi) a += kTwoPi;
    return a;
  }
  a = std::fmod(a, kTwoPi);
  if (a <= -kPi) a += kTwoPi;
  if (a > kPi) a -= kTwoPi;
  return a;
}

}  // namespace ratsim::geometry
