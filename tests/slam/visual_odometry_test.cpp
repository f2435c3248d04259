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

// --- Texture test ---

// Frames whose upper half (patch A, yaw) and lower half (patch B, speed) are either the random
// texture shifted by (dx, dy) or one flat grey: a sky above or a blank road below.
cv::Mat HalfFlatFrame(const cv::Mat& texture, const VisualOdometryParams& p, int dx, int dy, bool flat_top,
                      bool flat_bottom) {
  cv::Mat frame = Frame(texture, p, dx, dy);
  const int half = p.image_height_px / 2;
  if (flat_top) frame(cv::Rect(0, 0, p.image_width_px, half)).setTo(cv::Scalar(180));
  if (flat_bottom) frame(cv::Rect(0, half, p.image_width_px, p.image_height_px - half)).setTo(cv::Scalar(90));
  return frame;
}

VisualOdometryParams TexturedParams() {
  VisualOdometryParams p;  // aerial: A at 30 % height, B at 75 %, r 32, rho 10
  p.min_patch_texture = 0.05;
  return p;
}

TEST(PatchTexture, FlatWindowIsZero) {
  const cv::Mat flat(40, 40, CV_8U, cv::Scalar(123));
  EXPECT_EQ(PatchTexture(flat, 4, 4, 32, true), 0.0);
  EXPECT_EQ(PatchTexture(flat, 4, 4, 32, false), 0.0);
  EXPECT_EQ(PatchTexture(cv::Mat(40, 40, CV_8U, cv::Scalar(0)), 0, 0, 32, true), 0.0);  // black
}

TEST(PatchTexture, MeasuresAlongOneAxis) {
  // Vertical stripes 100 / 140 one pixel wide: every x neighbour differs by 40, no y neighbour.
  cv::Mat stripes(8, 8, CV_8U);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) stripes.at<uint8_t>(y, x) = x % 2 ? 140 : 100;
  EXPECT_DOUBLE_EQ(PatchTexture(stripes, 0, 0, 8, true), 40.0 / 120.0);
  EXPECT_EQ(PatchTexture(stripes, 0, 0, 8, false), 0.0);
  EXPECT_DOUBLE_EQ(PatchTexture(stripes.t(), 0, 0, 8, false), 40.0 / 120.0);
}

TEST(PatchTexture, IndependentOfBrightness) {
  const cv::Mat tex = RandomTexture(7, 40, 40);
  cv::Mat dim;
  tex.convertTo(dim, CV_8U, 0.5);
  cv::Mat dim_twice;
  dim.convertTo(dim_twice, CV_8U, 2.0);  // the same contrast as dim, doubled brightness
  EXPECT_NEAR(PatchTexture(dim, 2, 2, 32, true), PatchTexture(dim_twice, 2, 2, 32, true), 0.02);
  EXPECT_GT(PatchTexture(tex, 2, 2, 32, true), 0.5);  // uniform noise: ~85 / 127.5
}

TEST(VisualOdometryTexture, TexturedPatchesAreAccepted) {
  const VisualOdometryParams p = TexturedParams();
  const cv::Mat tex = RandomTexture(8, p.image_width_px + 2 * kMargin, p.image_height_px + 2 * kMargin);
  VisualOdometry vo(p);
  vo.Process(Frame(tex, p, 0, 0));
  const VisualOdometryResult r = vo.Process(Frame(tex, p, 3, 5));
  EXPECT_FALSE(r.patch_a_flat);
  EXPECT_FALSE(r.patch_b_flat);
  EXPECT_GT(r.patch_a_texture, p.min_patch_texture);
  EXPECT_GT(r.patch_b_texture, p.min_patch_texture);
  EXPECT_EQ(r.patch_a_dx_px, 3);
  EXPECT_EQ(r.patch_b_dy_px, 5);
}

TEST(VisualOdometryTexture, FlatSkyHoldsTheLastTurnRate) {
  const VisualOdometryParams p = TexturedParams();
  const cv::Mat tex = RandomTexture(9, p.image_width_px + 2 * kMargin, p.image_height_px + 2 * kMargin);
  VisualOdometry vo(p);
  vo.Process(Frame(tex, p, 0, 0));
  const VisualOdometryResult textured = vo.Process(Frame(tex, p, 2, 4));
  ASSERT_FALSE(textured.patch_a_flat);
  // Sky over patch A: its offset is not searched; the turn of the last textured frame is held,
  // the speed is still measured on the textured ground (4 -> 7 px).
  const VisualOdometryResult sky = vo.Process(HalfFlatFrame(tex, p, 2, 7, true, false));
  EXPECT_TRUE(sky.valid);
  EXPECT_TRUE(sky.patch_a_flat);
  EXPECT_FALSE(sky.patch_b_flat);
  EXPECT_EQ(sky.patch_a_texture, 0.0);
  EXPECT_EQ(sky.patch_a_dx_px, 0);
  EXPECT_EQ(sky.odometry.rotation_rad, textured.odometry.rotation_rad);
  EXPECT_NE(sky.odometry.rotation_rad, 0.0);
  EXPECT_EQ(sky.patch_b_dy_px, 3);
  EXPECT_NEAR(sky.odometry.translation_m, p.speed_gain_m_per_px * 3, 1e-12);
}

TEST(VisualOdometryTexture, FlatGroundHoldsTheLastSpeed) {
  const VisualOdometryParams p = TexturedParams();
  const cv::Mat tex = RandomTexture(10, p.image_width_px + 2 * kMargin, p.image_height_px + 2 * kMargin);
  VisualOdometry vo(p);
  vo.Process(Frame(tex, p, 0, 0));
  const VisualOdometryResult textured = vo.Process(Frame(tex, p, 1, 6));
  const VisualOdometryResult road = vo.Process(HalfFlatFrame(tex, p, -1, 6, false, true));
  EXPECT_FALSE(road.patch_a_flat);
  EXPECT_TRUE(road.patch_b_flat);
  EXPECT_EQ(road.patch_a_dx_px, -2);
  EXPECT_EQ(road.odometry.translation_m, textured.odometry.translation_m);
}

TEST(VisualOdometryTexture, WithoutHoldAFlatPatchReportsNoMotion) {
  VisualOdometryParams p = TexturedParams();
  p.hold_motion_when_flat = false;
  const cv::Mat tex = RandomTexture(11, p.image_width_px + 2 * kMargin, p.image_height_px + 2 * kMargin);
  VisualOdometry vo(p);
  vo.Process(Frame(tex, p, 0, 0));
  ASSERT_NE(vo.Process(Frame(tex, p, 2, 4)).odometry.rotation_rad, 0.0);
  const VisualOdometryResult flat = vo.Process(HalfFlatFrame(tex, p, 2, 4, true, true));
  EXPECT_TRUE(flat.valid);
  EXPECT_TRUE(flat.patch_a_flat);
  EXPECT_TRUE(flat.patch_b_flat);
  EXPECT_EQ(flat.odometry.rotation_rad, 0.0);
  EXPECT_EQ(flat.odometry.translation_m, 0.0);
}

TEST(VisualOdometryTexture, OffAtZero) {
  // 0 switches the test off: a flat frame is searched as before (and shows no motion).
  VisualOdometryParams p;
  p.min_patch_texture = 0;
  VisualOdometry vo(p);
  const cv::Mat grey(p.image_height_px, p.image_width_px, CV_8U, cv::Scalar(77));
  vo.Process(grey);
  const VisualOdometryResult r = vo.Process(grey);
  EXPECT_FALSE(r.patch_a_flat);
  EXPECT_FALSE(r.patch_b_flat);
}

TEST(VisualOdometryTexture, SuburbThresholdRejectsABareHorizonButNotNoise) {
  // The suburb's failure: sky above a grey road, one horizontal edge through patch A (no texture
  // along x), against the faint noise of a rendered facade (+-4 grey levels).
  VisualOdometryParams p;
  EXPECT_EQ(p.min_patch_texture, 0) << "off by default";
  p.min_patch_texture = 0.015;  // the suburb world's setting (scenarios' WorldDefaults)
  cv::Mat horizon(p.image_height_px, p.image_width_px, CV_8U, cv::Scalar(200));
  horizon(cv::Rect(0, 60, p.image_width_px, p.image_height_px - 60)).setTo(cv::Scalar(110));
  EXPECT_EQ(PatchTexture(horizon, 100, 44, p.patch_size_px, true), 0.0);
  EXPECT_GT(PatchTexture(horizon, 100, 44, p.patch_size_px, false), p.min_patch_texture);
  VisualOdometry vo(p);
  vo.Process(horizon);
  EXPECT_TRUE(vo.Process(horizon).patch_a_flat);
  std::mt19937 rng(14);
  std::uniform_int_distribution<int> noise(-4, 4);
  cv::Mat facade(p.image_height_px, p.image_width_px, CV_8U);
  for (int i = 0; i < facade.rows * facade.cols; ++i) facade.data[i] = static_cast<uint8_t>(120 + noise(rng));
  VisualOdometry vo2(p);
  vo2.Process(facade);
  const VisualOdometryResult r = vo2.Process(facade);
  EXPECT_FALSE(r.patch_a_flat);
  EXPECT_FALSE(r.patch_b_flat);
}

TEST(VisualOdometryTexture, CountsTheFramesItRejects) {
  const VisualOdometryParams p = TexturedParams();
  const cv::Mat tex = RandomTexture(12, p.image_width_px + 2 * kMargin, p.image_height_px + 2 * kMargin);
  VisualOdometry vo(p);
  vo.Process(Frame(tex, p, 0, 0));
  // 12 frames: every third has sky over A, every fourth a blank road under B.
  int flat_a = 0, flat_b = 0, expected_a = 0, expected_b = 0;
  for (int k = 1; k <= 12; ++k) {
    const bool sky = k % 3 == 0, road = k % 4 == 0;
    expected_a += sky;
    expected_b += road;
    const VisualOdometryResult r = vo.Process(HalfFlatFrame(tex, p, k % 5, 2 * (k % 4), sky, road));
    flat_a += r.patch_a_flat;
    flat_b += r.patch_b_flat;
  }
  EXPECT_EQ(flat_a, expected_a);
  EXPECT_EQ(flat_b, expected_b);
  EXPECT_EQ(flat_a, 4);
  EXPECT_EQ(flat_b, 3);
}

TEST(VisualOdometryTexture, SaveLoadKeepsTheHeldMotion) {
  const VisualOdometryParams p = TexturedParams();
  const cv::Mat tex = RandomTexture(13, p.image_width_px + 2 * kMargin, p.image_height_px + 2 * kMargin);
  VisualOdometry a(p);
  a.Process(Frame(tex, p, 0, 0));
  const VisualOdometryResult textured = a.Process(Frame(tex, p, 3, 2));
  std::stringstream buffer;
  BinaryWriter w(buffer);
  a.Save(w);
  VisualOdometry b(p);
  BinaryReader r(buffer);
  b.Load(r);
  const VisualOdometryResult flat = b.Process(HalfFlatFrame(tex, p, 3, 2, true, true));
  EXPECT_EQ(flat.odometry.rotation_rad, textured.odometry.rotation_rad);
  EXPECT_EQ(flat.odometry.translation_m, textured.odometry.translation_m);
}

}  // namespace
}  // namespace ratslam
