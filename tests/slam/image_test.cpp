#include "ratslam/image.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

namespace ratslam {
namespace {

// Seeded uniform noise, optionally smoothed: noise exercises every rounding, smooth images the
// values near a rounding boundary that real frames produce.
cv::Mat RandomImage(std::mt19937& rng, int width, int height, bool smooth) {
  cv::Mat out(height, width, CV_8U);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) out.at<uint8_t>(y, x) = static_cast<uint8_t>(byte(rng));
  if (smooth) cv::GaussianBlur(out, out, cv::Size(7, 7), 2.0);
  return out;
}

int Differences(const cv::Mat& a, const cv::Mat& b) {
  EXPECT_EQ(a.size(), b.size());
  EXPECT_EQ(a.type(), b.type());
  return cv::countNonZero(a != b);
}

TEST(GaussianBlurReflect, SameBytesAsOpenCvForEveryKernelAndSize) {
  std::mt19937 rng(16);
  for (int ksize = 1; ksize <= 41; ksize += 2) {
    for (int k = 0; k < 6; ++k) {
      // Widths below, at and above the 32-pixel vector step, odd sizes, the aerial frame.
      const int width = k == 0 ? 240 : std::max(ksize, static_cast<int>(rng() % 120) + 5);
      const int height = k == 0 ? 200 : std::max(ksize, static_cast<int>(rng() % 90) + 5);
      const cv::Mat in = RandomImage(rng, width, height, k % 2 == 1);
      cv::Mat expected;
      cv::GaussianBlur(in, expected, cv::Size(ksize, ksize), 0, 0, cv::BORDER_REFLECT);
      EXPECT_EQ(Differences(GaussianBlurReflect(in, ksize), expected), 0)
          << "ksize " << ksize << ", " << width << "x" << height;
    }
  }
}

TEST(GaussianBlurReflect, SaturatedAndFlatImages) {
  for (int value : {0, 1, 127, 254, 255}) {
    const cv::Mat in(200, 240, CV_8U, cv::Scalar(value));
    EXPECT_EQ(Differences(GaussianBlurReflect(in, 11), in), 0) << value;
  }
  // A white square on black: the largest sums next to the smallest.
  cv::Mat in(64, 70, CV_8U, cv::Scalar(0));
  in(cv::Rect(20, 10, 30, 40)).setTo(255);
  cv::Mat expected;
  cv::GaussianBlur(in, expected, cv::Size(11, 11), 0, 0, cv::BORDER_REFLECT);
  EXPECT_EQ(Differences(GaussianBlurReflect(in, 11), expected), 0);
}

TEST(ResizeArea, SameBytesAsOpenCvForReductions) {
  std::mt19937 rng(17);
  // Fractional factors in both axes, in one (the road frame: 10 x 7.5), whole factors (OpenCV's
  // other algorithm), an enlargement.
  const int cases[][4] = {{240, 200, 32, 32}, {320, 240, 32, 32}, {100, 90, 17, 13},
                          {77, 55, 10, 9},    {240, 200, 40, 40}, {33, 31, 32, 32},
                          {20, 20, 32, 32},   {241, 199, 31, 33}};
  for (const auto& c : cases) {
    for (int k = 0; k < 20; ++k) {
      const cv::Mat in = RandomImage(rng, c[0], c[1], k % 2 == 1);
      cv::Mat expected;
      cv::resize(in, expected, cv::Size(c[2], c[3]), 0, 0, cv::INTER_AREA);
      EXPECT_EQ(Differences(ResizeArea(in, cv::Size(c[2], c[3])), expected), 0)
          << c[0] << "x" << c[1] << " -> " << c[2] << "x" << c[3];
    }
  }
}

}  // namespace
}  // namespace ratslam
