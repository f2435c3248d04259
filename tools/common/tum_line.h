// One line of a TUM trajectory file for a planar pose, in ratsim's exact number format.
#pragma once

#include <cmath>
#include <string>

#include <fmt/format.h>

#include "ratsim/text/number_text.h"

namespace ratsim {

// "t x y 0 0 0 qz qw" with qx = qy = 0.
inline std::string TumLine(double t, double x, double y, double yaw) {
  return fmt::format("{} {} {} 0 0 0 {} {}\n", ExactNumber(t), ExactNumber(x), ExactNumber(y),
                     ExactNumber(std::sin(yaw / 2)), ExactNumber(std::cos(yaw / 2)));
}

}  // namespace ratsim
