#include "ratslam/sad.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <random>
#include <string>
#include <vector>

namespace ratslam {
namespace {

std::vector<uint8_t> RandomBlock(std::mt19937& rng, int n) {
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<uint8_t> v(n);
  for (uint8_t& b : v) b = static_cast<uint8_t>(byte(rng));
  return v;
}

class SadSizes : public ::testing::TestWithParam<int> {};

TEST_P(SadSizes, BoundedEqualsScalarBelowBound) {
  const int n = GetParam();
  std::mt19937 rng(1234u + static_cast<unsigned>(n));
  for (int trial = 0; trial < 200; ++trial) {
    const std::vector<uint8_t> a = RandomBlock(rng, n), b = RandomBlock(rng, n);
    // Independent reference: plain loop, not the library's scalar kernel.
    uint32_t expected = 0;
    for (int i = 0; i < n; ++i) expected += static_cast<uint32_t>(std::abs(a[i] - b[i]));
    ASSERT_EQ(SadScalar(a.data(), b.data(), n), expected);
    EXPECT_EQ(SadBounded(a.data(), b.data(), n, UINT32_MAX), expected);
    EXPECT_EQ(SadBounded(a.data(), b.data(), n, expected + 1), expected);
  }
}

TEST_P(SadSizes, ReturnsAtLeastBoundWhenReached) {
  const int n = GetParam();
  std::mt19937 rng(99u + static_cast<unsigned>(n));
  for (int trial = 0; trial < 200; ++trial) {
    const std::vector<uint8_t> a = RandomBlock(rng, n), b = RandomBlock(rng, n);
    const uint32_t exact = SadScalar(a.data(), b.data(), n);
    ASSERT_GT(exact, 0u);
    for (uint32_t bound : {exact, exact / 2 + 1, exact / 7 + 1, 1u}) {
      const uint32_t got = SadBounded(a.data(), b.data(), n, bound);
      EXPECT_GE(got, bound) << "bound " << bound << " exact " << exact;
      EXPECT_LE(got, exact);  // an early exit is a partial sum, never more than the total
    }
  }
}

TEST_P(SadSizes, ExtremesAndIdentity) {
  const int n = GetParam();
  const std::vector<uint8_t> zeros(n, 0), full(n, 255);
  EXPECT_EQ(SadBounded(zeros.data(), full.data(), n, UINT32_MAX), 255u * n);
  EXPECT_EQ(SadBounded(full.data(), zeros.data(), n, UINT32_MAX), 255u * n);
  std::mt19937 rng(7);
  const std::vector<uint8_t> a = RandomBlock(rng, n);
  EXPECT_EQ(SadBounded(a.data(), a.data(), n, 1), 0u);
}

TEST_P(SadSizes, DifferenceInLastChunkOnlyIsSeen) {
  const int n = GetParam();
  std::vector<uint8_t> a(n, 100), b(n, 100);
  b[n - 1] = 103;
  a[n - kSadChunkBytes] = 90;
  EXPECT_EQ(SadBounded(a.data(), b.data(), n, UINT32_MAX), 13u);
  EXPECT_EQ(SadScalar(a.data(), b.data(), n), 13u);
}

INSTANTIATE_TEST_SUITE_P(Sizes, SadSizes, ::testing::Values(64, 576, 960));

TEST(Sad, PaddedBlockBytes) {
  EXPECT_EQ(PaddedBlockBytes(1), 64);
  EXPECT_EQ(PaddedBlockBytes(64), 64);
  EXPECT_EQ(PaddedBlockBytes(65), 128);
  EXPECT_EQ(PaddedBlockBytes(24 * 24), 576);
  EXPECT_EQ(PaddedBlockBytes(30 * 30), 960);
}

TEST(Sad, KernelNameHonoursForcedKernel) {
  const std::string name = SadKernelName();
  EXPECT_TRUE(name == "avx2" || name == "sse2" || name == "scalar") << name;
  if (const char* forced = std::getenv("RATSLAM_SAD_KERNEL")) {
    const std::string want = forced;
    if (want == "scalar" || want == "sse2") {
#if defined(__x86_64__) || defined(__i386__)
      EXPECT_EQ(name, want);
#else
      EXPECT_EQ(name, "scalar");
#endif
    }
  }
}

}  // namespace
}  // namespace ratslam
