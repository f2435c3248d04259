#include "ratsim/geometry/angles.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ratslam/angles.h"

namespace ratsim::geometry {
namespace {

TEST(WrapAngle, PlusPiStaysAndMinusPiBecomesPlusPi) {
  EXPECT_EQ(WrapAngle(kPi), kPi);
  EXPECT_EQ(WrapAngle(-kPi), kPi);
  EXPECT_EQ(WrapAngle(3 * kPi), kPi);
  EXPECT_EQ(WrapAngle(-3 * kPi), kPi);
}

TEST(WrapAngle, InRangeAnglesComeBackUnchanged) {
  for (double a : {0.0, -0.0, 1e-300, 0.1, -0.1, 3.0, -3.0, std::nextafter(-kPi, 0.0)}) {
    EXPECT_EQ(std::signbit(WrapAngle(a)), std::signbit(a)) << a;
    EXPECT_EQ(WrapAngle(a), a) << a;
  }
}

TEST(WrapAngle, MultiplesOfTwoPiGiveZero) {
  EXPECT_EQ(WrapAngle(kTwoPi), 0.0);
  EXPECT_EQ(WrapAngle(-kTwoPi), 0.0);
  EXPECT_TRUE(std::signbit(WrapAngle(-kTwoPi)));  // fmod's sign, as slam's copy
  EXPECT_EQ(WrapAngle(4 * kTwoPi), 0.0);
}

TEST(WrapAngle, LargeMultiplesLandInRangeOnTheRightAngle) {
  for (double k : {3.0, 10.0, 1000.0, -7.0, -12345.0}) {
    const double a = 0.25 + k * kTwoPi;
    const double w = WrapAngle(a);
    EXPECT_GT(w, -kPi);
    EXPECT_LE(w, kPi);
    EXPECT_NEAR(w, 0.25, 1e-9 * std::abs(k)) << k;
  }
  EXPECT_TRUE(std::isnan(WrapAngle(std::nan(""))));
}

// The branches of WrapAngle are an optimisation of the fmod definition: same bits everywhere.
TEST(WrapAngle, EqualsTheFmodDefinitionBitForBit) {
  const auto by_fmod = [](double a) {
    a = std::fmod(a, kTwoPi);
    if (a <= -kPi) a += kTwoPi;
    if (a > kPi) a -= kTwoPi;
    return a;
  };
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-20, 20);
  for (int i = 0; i < 100000; ++i) {
    const double a = u(rng);
    const double w = WrapAngle(a), f = by_fmod(a);
    ASSERT_EQ(w, f) << a;
    ASSERT_EQ(std::signbit(w), std::signbit(f)) << a;
  }
}

// slam keeps its own copy (it depends on nothing of ours): it must stay the same function.
TEST(WrapAngle, SlamCopyIsTheSameFunction) {
  EXPECT_EQ(ratslam::kPi, kPi);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-100, 100);
  for (int i = 0; i < 100000; ++i) {
    const double a = u(rng);
    ASSERT_EQ(ratslam::WrapPi(a), WrapAngle(a)) << a;
  }
  for (double a : {kPi, -kPi, kTwoPi, -kTwoPi, 2 * kTwoPi, -2 * kTwoPi}) {
    EXPECT_EQ(ratslam::WrapPi(a), WrapAngle(a));
    EXPECT_EQ(std::signbit(ratslam::WrapPi(a)), std::signbit(WrapAngle(a)));
  }
}

}  // namespace
}  // namespace ratsim::geometry
