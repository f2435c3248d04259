// Numbers in ratsim's own CSV and text outputs: the shortest representation that reads back to
// the same double, so outputs are exact and the same bytes on every run. NaN prints as "nan".
#pragma once

#include <cmath>
#include <string>

#include <fmt/format.h>

namespace ratsim {

inline std::string ExactNum(double v) {
  if (std::isnan(v)) return "nan";
  return fmt::format("{}", v);
}

// One TUM trajectory line of a planar pose: "t x y 0 0 0 qz qw" with qx = qy = 0.
inline std::string TumLine(double t, double x, double y, double yaw) {
  return fmt::format("{} {} {} 0 0 0 {} {}\n", ExactNum(t), ExactNum(x), ExactNum(y), ExactNum(std::sin(yaw / 2)),
                     ExactNum(std::cos(yaw / 2)));
}

}  // namespace ratsim
