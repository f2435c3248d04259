#include "ratslam/visual_odometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

#include "ratslam/angles.h"
#include "ratslam/params.h"

namespace ratslam {
namespace {

// Seeded random texture, larger than a frame so windows can be cut at any offset.
cv::Mat RandomTexture(unsigned seed, int width, int height) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> byte(0, 255);
  cv::Mat out(height, width, CV_8U);
  for (int i = 0; i < width * height; ++i) out.data[i] = static_cast<uint8_t>(byte(rng));
  return out;
}

constexpr int kMargin = 30;

// The frame whose content is the reference frame's displaced by (dx, dy):
// frame(x, y) = reference(x - dx, y - dy).
cv::Mat Frame(const cv::Mat& texture, const VisualOdometryParams& p, int dx, int dy) {
  return texture(cv::Rect(kMargin - dx, kMargin - dy, p.image_width_px, p.image_height_px)).clone();
}

class VisualOdometryPresets : public ::testing::TestWithParam<const char*> {
 protected:
  VisualOdometryParams Params() const { return PresetByName(GetParam()).odometry; }
};

TEST_P(VisualOdometryPresets, FirstFrameIsInvalid) {
  const VisualOdometryParams p = Params();
  VisualOdometry vo(p);
  const cv::Mat tex = RandomTexture(1, p.image_width_px + 2 * kMargin, p.image_height_px + 2 * kMargin);
  const VisualOdometryResult first = vo.Process(Frame(tex, p, 0, 0));
  EXPECT_FALSE(first.valid);
  EXPECT_EQ(first.odometry.translation_m, 0.0);
  EXPECT_EQ(first.odometry.rotation_rad, 0.0);
  const VisualOdometryResult second = vo.Process(Frame(tex, p, 0, 0));
  EXPECT_TRUE(second.valid);
  EXPECT_EQ(second.odometry.translation_m, 0.0);
  EXPECT_EQ(second.odometry.rotation_rad, 0.0);
  vo.Reset();
  EXPECT_FALSE(vo.Process(Frame(tex, p, 3, 0)).valid);
}

TEST_P(VisualOdometryPresets, HorizontalShiftIsRotation) {
  const VisualOdometryParams p = Params();
  const cv::Mat tex = RandomTexture(2, p.image_width_px + 2 * kMargin, p.image_height_px + 2 * kMargin);
  for (int k : {1, 3, -4, 7, -10}) {
    VisualOdometry vo(p);
    vo.Process(Frame(tex, p, 0, 0));
    const VisualOdometryResult r = vo.Process(Frame(tex, p, k, 0));
    ASSERT_TRUE(r.valid);
    EXPECT_EQ(r.patch_a_dx_px, k);
    EXPECT_EQ(r.patch_a_dy_px, 0);
    // Content moving right (k > 0) is a turn to the left: positive, counter-clockwise.
    EXPECT_NEAR(r.odometry.rotation_rad, p.yaw_gain_deg_per_px * k * kPi / 180, 1e-12) << k;
    EXPECT_EQ(r.odometry.translation_m, 0.0) << k;
  }
}

TEST_P(VisualOdometryPresets, VerticalShiftIsTranslation) {
  const VisualOdometryParams p = Params();
  const cv::Mat tex = RandomTexture(3, p.image_width_px + 2 * kMargin, p.image_height_px + 2 * kMargin);
  for (int k : {1, 5, -2, 10}) {
    VisualOdometry vo(p);
    vo.Process(Frame(tex, p, 0, 0));
    const VisualOdometryResult r = vo.Process(Frame(tex, p, 0, k));
    ASSERT_TRUE(r.valid);
    EXPECT_EQ(r.patch_b_dy_px, k);
    EXPECT_EQ(r.patch_b_dx_px, 0);
    // Ground flowing down the image (k > 0) is forward motion.
    EXPECT_NEAR(r.odometry.translation_m, p.speed_gain_m_per_px * k, 1e-12) << k;
    EXPECT_EQ(r.odometry.rotation_rad, 0.0) << k;
  }
}

TEST_P(VisualOdometryPresets, DiagonalShiftGivesBoth) {
  const VisualOdometryParams p = Params();
  const cv::Mat tex = RandomTexture(4, p.image_width_px + 2 * kMargin, p.image_height_px + 2 * kMargin);
  VisualOdometry vo(p);
  vo.Process(Frame(tex, p, 0, 0));
  const VisualOdometryResult r = vo.Process(Frame(tex, p, -3, 6));
  EXPECT_NEAR(r.odometry.rotation_rad, p.yaw_gain_deg_per_px * -3 * kPi / 180, 1e-12);
  EXPECT_NEAR(r.odometry.translation_m, p.speed_gain_m_per_px * 6, 1e-12);
  // Each frame is compared with the one just before it.
  const VisualOdometryResult next = vo.Process(Frame(tex, p, -1, 8));
  EXPECT_EQ(next.patch_a_dx_px, 2);
  EXPECT_EQ(next.patch_b_dy_px, 2);
}

TEST_P(VisualOdometryPresets, BrightnessChangeDoesNotLookLikeMotion) {
  const VisualOdometryParams p = Params();
  const cv::Mat tex = RandomTexture(5, p.image_width_px + 2 * kMargin, p.image_height_px + 2 * kMargin);
  VisualOdometry vo(p);
  vo.Process(Frame(tex, p, 0, 0));
  cv::Mat dimmer;
  Frame(tex, p, 2, 4).convertTo(dimmer, CV_8U, 0.6);  // patches are normalised to 50 % mean
  const VisualOdometryResult r = vo.Process(dimmer);
  EXPECT_EQ(r.patch_a_dx_px, 2);
  EXPECT_EQ(r.patch_b_dy_px, 4);
}

INSTANTIATE_TEST_SUITE_P(Presets, VisualOdometryPresets, ::testing::Values("aerial", "road"));

TEST(VisualOdometry, RejectsWrongImages) {
  const VisualOdometryParams p;
  VisualOdometry vo(p);
  EXPECT_THROW(vo.Process(cv::Mat(p.image_height_px, p.image_width_px + 1, CV_8U, cv::Scalar(1))),
               std::invalid_argument);
  EXPECT_THROW(vo.Process(cv::Mat(p.image_height_px, p.image_width_px, CV_8UC3, cv::Scalar(1, 2, 3))),
               std::invalid_argument);
  EXPECT_THROW(vo.Process(cv::Mat()), std::invalid_argument);
}

TEST(VisualOdometry, SaveLoadKeepsThePreviousFrame) {
  const VisualOdometryParams p;
  const cv::Mat tex = RandomTexture(6, p.image_width_px + 2 * kMargin, p.image_height_px + 2 * kMargin);
  VisualOdometry a(p);
  a.Process(Frame(tex, p, 0, 0));
  std::stringstream buffer;
  BinaryWriter w(buffer);
  a.Save(w);
  VisualOdometry b(p);
  BinaryReader r(buffer);
  b.Load(r);
  const VisualOdometryResult rb = b.Process(Frame(tex, p, 4, -2));
  EXPECT_TRUE(rb.valid);
  EXPECT_EQ(rb.patch_a_dx_px, 4);
  EXPECT_EQ(rb.patch_b_dy_px, -2);
}

}  // namespace
}  // namespace ratslam
