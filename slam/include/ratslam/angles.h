// pi and the angle wrap of the SLAM core. slam depends on nothing of ours, so these are its own
// copies of ratsim::geometry's kPi and WrapAngle (sim/geometry_include/ratsim/geometry/angles.h):
// the same value, the same convention (-pi, pi], the same bits. Keep the two identical.
#pragma once

#include <cmath>

namespace ratslam {

inline constexpr double kPi = 3.14159265358979323846;

// The angle equal to `a` modulo 2 pi in (-pi, pi]. Relaxation calls this three times per link
// with inputs within a few pi of the range, where an fmod call would dominate. Branches give the
// same bits there: fmod is exact, and for |a| in [pi, 4 pi) so is a -/+ 2 pi (Sterbenz), so both
// paths compute the same values with the same final correction. Everything else (and NaN, which
// fails every comparison) takes fmod.
inline double WrapPi(double a) {
  constexpr double kTwoPi = 2 * kPi;
  if (a > -kPi && a <= kPi) return a;
  if (a > kPi && a < 2 * kTwoPi) {
    a -= kTwoPi;
    if (a > kPi) a -= kTwoPi;
    return a;
  }
  if (a <= -kPi && a > -2 * kTwoPi) {
    if (a == -kTwoPi) return -0.0;  // fmod keeps the sign of a zero result
    a += kTwoPi;
    if (a <= -kPi) a += kTwoPi;
    return a;
  }
  a = std::fmod(a, kTwoPi);
  if (a <= -kPi) a += kTwoPi;
  if (a > kPi) a -= kTwoPi;
  return a;
}

}  // namespace ratslam
