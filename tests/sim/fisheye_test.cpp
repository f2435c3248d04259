#include "ratsim/sim/fisheye.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "ratsim/geometry/angles.h"

namespace ratsim::sim {
namespace {

// A 20 m box room with walls of different grey levels and a red ball 60 degrees left of +x.
constexpr char kRoom[] = R"(
<mujoco>
  <visual><headlight ambient="0.6 0.6 0.6" diffuse="0.3 0.3 0.3"/></visual>
  <worldbody>
    <light pos="0 0 9" dir="0 0 -1" diffuse="0.5 0.5 0.5"/>
    <geom type="plane" size="10 10 0.1" rgba="0.3 0.3 0.3 1"/>
    <geom type="box" pos="10 0 3" size="0.1 10 3" rgba="0.9 0.9 0.9 1"/>
    <geom type="box" pos="-10 0 3" size="0.1 10 3" rgba="0.2 0.2 0.6 1"/>
    <geom type="box" pos="0 10 3" size="10 0.1 3" rgba="0.2 0.6 0.2 1"/>
    <geom type="box" pos="0 -10 3" size="10 0.1 3" rgba="0.6 0.6 0.2 1"/>
    <geom name="ball" type="sphere" pos="2.5 4.330127 1.5" size="0.3" rgba="1 0 0 1"/>
  </worldbody>
</mujoco>)";

CameraView Forward() {
  CameraView v;
  v.pos_m = {0, 0, 1.5};
  v.forward = {1, 0, 0};
  v.up = {0, 0, 1};
  return v;
}

TEST(Fisheye, PixelRaysFollowTheEquidistantModel) {
  FisheyeRig rig(FisheyeModel{240, 200, 170, 0});
  const double f = rig.model().focal_px();
  EXPECT_NEAR(f, 120 / (85 * geometry::kPi / 180), 1e-9);
  std::array<double, 3> d;
  ASSERT_TRUE(rig.PixelRay(120, 100, &d));
  EXPECT_NEAR(d[2], 1, 1e-12);
  // 50 degrees to the right of the centre.
  ASSERT_TRUE(rig.PixelRay(120 + f * 50 * geometry::kPi / 180, 100, &d));
  EXPECT_NEAR(std::acos(d[2]) * 180 / geometry::kPi, 50, 1e-9);
  EXPECT_GT(d[0], 0);
  EXPECT_NEAR(d[1], 0, 1e-12);
  // Up is up.
  ASSERT_TRUE(rig.PixelRay(120, 100 - f * 0.5, &d));
  EXPECT_GT(d[1], 0);
  // Corners of a 240x200 image lie beyond 85 degrees.
  EXPECT_FALSE(rig.PixelRay(0.5, 0.5, &d));
  EXPECT_EQ(rig.faces_rendered(), 5);
  EXPECT_EQ(FisheyeRig(FisheyeModel{64, 64, 60, 0}).faces_rendered(), 1);
  EXPECT_THROW(FisheyeRig(FisheyeModel{4, 64, 170, 0}), SimError);
}

TEST(Fisheye, CentreMatchesAPinholeAndOffAxisObjectsLandAtFTheta) {
  World world = World::FromString(kRoom);
  auto renderer = MakeRenderer();
  FisheyeRig rig(FisheyeModel{240, 200, 170, 0});
  const Frame fish = rig.Render(*renderer, world, Forward());
  ASSERT_EQ(fish.bgr.size(), cv::Size(240, 200));
  ASSERT_EQ(fish.depth_m.type(), CV_32F);
  CameraView pin = Forward();
  pin.fovy_deg = 90;
  const Frame p = renderer->Render(world, pin, 162, 162);
  // Straight ahead: the +x wall 9.9 m away, same colour and range.
  EXPECT_NEAR(fish.depth_m.at<float>(100, 120), 9.9, 0.02);  // inner face of the wall
  const cv::Vec3b a = fish.bgr.at<cv::Vec3b>(100, 120), b = p.bgr.at<cv::Vec3b>(81, 81);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], b[c], 6);
  // The red ball is 60 degrees left, at the camera's height: column 120 - f * 60 deg.
  double sum_col = 0;
  int red = 0;
  for (int row = 0; row < 200; ++row) {
    for (int col = 0; col < 240; ++col) {
      const cv::Vec3b px = fish.bgr.at<cv::Vec3b>(row, col);
      if (px[2] > 150 && px[1] < 60 && px[0] < 60) {
        sum_col += col + 0.5;
        ++red;
      }
    }
  }
  ASSERT_GT(red, 5);
  EXPECT_NEAR(sum_col / red, 120 - rig.model().focal_px() * geometry::kPi / 3, 1.5);
  // Range along pixel rays agrees with mj_ray in every direction of the image circle.
  int checked = 0;
  for (int row = 5; row < 200; row += 17) {
    for (int col = 5; col < 240; col += 19) {
      std::array<double, 3> d;
      if (!rig.PixelRay(col + 0.5, row + 0.5, &d)) {
        EXPECT_TRUE(std::isinf(fish.depth_m.at<float>(row, col)));
        EXPECT_EQ(rig.mask().at<uint8_t>(row, col), 0);
        continue;
      }
      // Camera frame (x right = -y world, y up = z, z forward = x) to world.
      const mjtNum dir[3] = {d[2], -d[0], d[1]};
      const mjtNum pos[3] = {0, 0, 1.5};
      int geom = -1;
      const double range = mj_ray(world.model(), world.data(), pos, dir, nullptr, 1, -1, &geom);
      if (range < 0) continue;
      // Nearest-pixel sampling of a 162 px face: allow the range change across half a face pixel.
      EXPECT_NEAR(fish.depth_m.at<float>(row, col), range, 0.03 * range + 0.05)
          << "pixel " << col << "," << row;
      ++checked;
    }
  }
  EXPECT_GT(checked, 80);
}

// Cropping each face to the rectangle the remap samples leaves the image as it was and renders
// about half the pixels of a 170-degree 240x200 rig.
TEST(Fisheye, CroppedFacesGiveTheWholeFacesImage) {
  World world = World::FromString(kRoom);
  auto renderer = MakeRenderer();
  FisheyeModel whole{240, 200, 170, 0};
  whole.crop_faces = false;
  FisheyeModel cropped = whole;
  cropped.crop_faces = true;
  const FisheyeRig a(whole), b(cropped);
  EXPECT_EQ(a.faces_rendered(), b.faces_rendered());
  EXPECT_EQ(a.face_pixels_rendered(), 5 * 162 * 162);
  EXPECT_LT(b.face_pixels_rendered(), 0.6 * a.face_pixels_rendered());
  EXPECT_GT(b.face_pixels_rendered(), 0.4 * a.face_pixels_rendered());
  CameraView view = Forward();
  view.forward = {1, 0.3, -0.2};  // walls, floor and ball in every face
  const Frame fa = a.Render(*renderer, world, view);
  const Frame fb = b.Render(*renderer, world, view);
  cv::Mat diff;
  cv::absdiff(fa.bgr, fb.bgr, diff);
  const int inside = cv::countNonZero(a.mask());
  EXPECT_LE(cv::countNonZero(diff.reshape(1) > 2), inside / 200);
  EXPECT_LT(cv::mean(diff)[0], 0.05);
  int depth_same = 0;
  for (int r = 0; r < fa.depth_m.rows; ++r) {
    for (int c = 0; c < fa.depth_m.cols; ++c) {
      const float x = fa.depth_m.at<float>(r, c), y = fb.depth_m.at<float>(r, c);
      depth_same += (std::isinf(x) && std::isinf(y)) || std::abs(x - y) <= 1e-3f * x;
    }
  }
  EXPECT_GE(depth_same, static_cast<int>(fa.depth_m.total()) * 995 / 1000);
}

TEST(Fisheye, SameStateSameBytes) {
  World world = World::FromString(kRoom);
  auto r1 = MakeRenderer();
  auto r2 = MakeRenderer();
  FisheyeRig rig(FisheyeModel{120, 100, 170, 0});
  const Frame a = rig.Render(*r1, world, Forward());
  const Frame b = rig.Render(*r2, world, Forward());
  EXPECT_EQ(cv::norm(a.bgr, b.bgr, cv::NORM_INF), 0);
  EXPECT_EQ(std::memcmp(a.depth_m.data, b.depth_m.data, a.depth_m.total() * sizeof(float)), 0);
}

}  // namespace
}  // namespace ratsim::sim
