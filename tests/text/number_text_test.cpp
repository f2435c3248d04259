// The number formats ratsim writes: each named format on the edge cases that tell them apart
// (negative zero, NaN, infinities, tiny and large values, rounding at the last decimal).
#include "ratsim/text/number_text.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>

namespace ratsim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(ExactNumber, IsTheShortestTextThatReadsBackToTheSameDouble) {
  EXPECT_EQ(ExactNumber(0.1), "0.1");
  EXPECT_EQ(ExactNumber(1.0 / 3), "0.3333333333333333");
  EXPECT_EQ(ExactNumber(100000), "100000");
  EXPECT_EQ(ExactNumber(1e-7), "1e-07");
  EXPECT_EQ(ExactNumber(-2.5), "-2.5");
  for (double v : {0.1, 1.0 / 3, 6.02214076e23, -1e-300, 123456.789, 5e-324}) {
    EXPECT_EQ(std::strtod(ExactNumber(v).c_str(), nullptr), v) << ExactNumber(v);
  }
}

TEST(ExactNumber, KeepsTheSignOfZeroAndWritesNanWithoutSign) {
  EXPECT_EQ(ExactNumber(-0.0), "-0");
  EXPECT_EQ(ExactNumber(std::nan("")), "nan");
  EXPECT_EQ(ExactNumber(-std::nan("")), "nan");
  EXPECT_EQ(ExactNumber(kInf), "inf");
  EXPECT_EQ(ExactNumber(-kInf), "-inf");
}

TEST(ExactNumberUnsignedZero, DiffersFromExactNumberOnlyAtNegativeZero) {
  EXPECT_EQ(ExactNumberUnsignedZero(-0.0), "0");
  EXPECT_EQ(ExactNumberUnsignedZero(0.0), "0");
  for (double v : {0.1, -2.5, 1e-7, 100000.0, kInf, -kInf, std::nan("")}) {
    EXPECT_EQ(ExactNumberUnsignedZero(v), ExactNumber(v));
  }
}

TEST(JsonNumberText, WritesNullForWhatJsonCannotHold) {
  EXPECT_EQ(JsonNumberText(std::nan("")), "null");
  EXPECT_EQ(JsonNumberText(kInf), "null");
  EXPECT_EQ(JsonNumberText(-kInf), "null");
  EXPECT_EQ(JsonNumberText(-0.0), "0");
  EXPECT_EQ(JsonNumberText(0.25), "0.25");
  EXPECT_EQ(JsonNumberText(1e-7), "1e-07");
}

TEST(YamlNumber, SpellsInfinitiesAsYamlDoes) {
  EXPECT_EQ(YamlNumber(kInf), ".inf");
  EXPECT_EQ(YamlNumber(-kInf), "-.inf");
  EXPECT_EQ(YamlNumber(0.1), "0.1");
  EXPECT_EQ(YamlNumber(-0.0), "-0");
  EXPECT_EQ(YamlNumber(1e300), "1e+300");
}

TEST(TrimmedFixed4, RoundsToFourDecimalsAndTrimsTrailingZeros) {
  EXPECT_EQ(TrimmedFixed4(0.25), "0.25");
  EXPECT_EQ(TrimmedFixed4(3), "3");
  EXPECT_EQ(TrimmedFixed4(100), "100");  // zeros before the point stay
  EXPECT_EQ(TrimmedFixed4(-1.5), "-1.5");
  EXPECT_EQ(TrimmedFixed4(1.23456), "1.2346");
  EXPECT_EQ(TrimmedFixed4(2.00001), "2");
}

TEST(TrimmedFixed4, NeverWritesNegativeZero) {
  EXPECT_EQ(TrimmedFixed4(-0.0), "0");
  EXPECT_EQ(TrimmedFixed4(-4e-5), "0");  // would print as -0.0000
  EXPECT_EQ(TrimmedFixed4(4e-5), "0");
}

TEST(FixedDecimals, IsPrintfsFixedNotation) {
  EXPECT_EQ(FixedDecimals(0.5, 3), "0.500");
  EXPECT_EQ(FixedDecimals(2.0 / 3, 4), "0.6667");
  EXPECT_EQ(FixedDecimals(-0.0, 3), "-0.000");  // unlike TrimmedFixed4, the sign stays
  EXPECT_EQ(FixedDecimals(12.5, 0), "12");      // round half to even at .5
}

}  // namespace
}  // namespace ratsim
