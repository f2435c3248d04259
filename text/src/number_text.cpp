#include "ratsim/text/number_text.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>

namespace ratsim {

std::string ExactNumber(double v) {
  if (std::isnan(v)) return "nan";
  return fmt::format("{}", v);
}

std::string ExactNumberUnsignedZero(double v) {
  if (std::isnan(v)) return "nan";
  return fmt::format("{}", v == 0 ? 0.0 : v);
}

std::string JsonNumberText(double v) {
  if (!std::isfinite(v)) return "null";
  return fmt::format("{}", v == 0 ? 0.0 : v);
}

std::string YamlNumber(double v) {
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  return fmt::format("{}", v);
}

std::string TrimmedFixed4(double v) {
  if (std::abs(v) < 5e-5) v = 0;  // no "-0"
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4f", v);
  std::string s(buf);
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

std::string FixedDecimals(double v, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace ratsim
