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

}  // namespace ratsim
