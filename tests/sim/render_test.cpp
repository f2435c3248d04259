#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>

#include "ratsim/sim/depth_picture.h"
#include "ratsim/sim/lights.h"
#include "osmesa_renderer.h"
#include "ratsim/sim/range_sensors.h"
#include "ratsim/sim/renderer.h"
#include "render_scenes.h"

namespace ratsim::sim {
namespace {

using test::ExpectDepthMatchesRays;
using test::kDrawnGroups;
using test::kScene;  // the lit room shared with the other backend's tests
using test::Norm;
using test::SameBytes;
using test::Unit;

// Writes a frame for a person to look at when RATSIM_TEST_IMAGE_DIR is set.
void MaybeSave(const std::string& name, const Frame& f) {
  const char* dir = std::getenv("RATSIM_TEST_IMAGE_DIR");
  if (!dir) return;
  if (!f.bgr.empty()) cv::imwrite(std::string(dir) + "/" + name + "_rgb.png", f.bgr);
  if (!f.depth_m.empty()) {
    cv::imwrite(std::string(dir) + "/" + name + "_depth.png", WriteDepthPicture(f.depth_m, 0, 8));
  }
}

double MeanIntensity(const cv::Mat& bgr) {
  const cv::Scalar m = cv::mean(bgr);
  return (m[0] + m[1] + m[2]) / 3;
}

// Pixel (col, row) where a world point projects (inverse of PixelDirection).
cv::Point Project(const CameraView& v, int w, int h, const std::array<double, 3>& p) {
  const auto f = Unit(v.forward);
  const std::array<double, 3> r0 = {f[1] * v.up[2] - f[2] * v.up[1], f[2] * v.up[0] - f[0] * v.up[2],
                                    f[0] * v.up[1] - f[1] * v.up[0]};
  const auto rt = Unit(r0);
  const std::array<double, 3> up = {rt[1] * f[2] - rt[2] * f[1], rt[2] * f[0] - rt[0] * f[2],
                                    rt[0] * f[1] - rt[1] * f[0]};
  const std::array<double, 3> d = {p[0] - v.pos_m[0], p[1] - v.pos_m[1], p[2] - v.pos_m[2]};
  const double z = d[0] * f[0] + d[1] * f[1] + d[2] * f[2];
  const double x = (d[0] * rt[0] + d[1] * rt[1] + d[2] * rt[2]) / z;
  const double y = (d[0] * up[0] + d[1] * up[1] + d[2] * up[2]) / z;
  const double px = 2.0 * std::tan(v.fovy_deg * mjPI / 360.0) / h;
  return {static_cast<int>(std::floor(x / px + 0.5 * w)), static_cast<int>(std::floor(0.5 * h - y / px))};
}

TEST(RenderDepth, FixedCameraDepthMatchesRaysAlongPixels) {
  World world = World::FromString(kScene, "scene.xml");
  OsmesaRenderer renderer;
  const int cam = world.CameraId("front");
  const Frame f = renderer.Render(world, cam, 240, 200);
  MaybeSave("front", f);
  ASSERT_EQ(f.depth_m.type(), CV_32FC1);
  ASSERT_EQ(f.depth_m.size(), cv::Size(240, 200));
  ExpectDepthMatchesRays(world, FixedCameraView(world, cam), f);
}

TEST(RenderDepth, FreeCameraDepthMatchesRaysAlongPixels) {
  World world = World::FromString(kScene, "scene.xml");
  OsmesaRenderer renderer;
  CameraView view;
  view.pos_m = {0.2, 1.5, 1.2};
  view.forward = {1, -0.6, -0.35};
  view.up = {0, 0, 1};
  view.fovy_deg = 75;
  const Frame f = renderer.Render(world, view, 200, 160);
  MaybeSave("free", f);
  ExpectDepthMatchesRays(world, view, f);
}

// An off-axis window over part of a full view's pixel grid renders that part of the full image:
// same pixel centres, so (up to float rounding at triangle edges) the same bytes; depth too.
TEST(RenderDepth, OffAxisWindowRendersItsPartOfTheFullImage) {
  World world = World::FromString(kScene, "scene.xml");
  OsmesaRenderer renderer;
  CameraView full;
  full.pos_m = {0.2, 1.5, 1.2};
  full.forward = {1, -0.6, -0.35};
  full.up = {0, 0, 1};
  full.fovy_deg = 90;
  const int n = 200;
  const Frame whole = renderer.Render(world, full, n, n);
  const cv::Rect part(37, 120, 150, 61);  // off-centre on both axes
  CameraView window = full;
  const double px = 2.0 / n;
  window.window = ImageWindow{-1 + px * part.x, -1 + px * (part.x + part.width),
                              1 - px * (part.y + part.height), 1 - px * part.y};
  const Frame f = renderer.Render(world, window, part.width, part.height);
  ASSERT_EQ(f.bgr.size(), part.size());
  cv::Mat diff;
  cv::absdiff(f.bgr, whole.bgr(part), diff);
  const int differing = cv::countNonZero(diff.reshape(1) > 2);
  EXPECT_LE(differing, part.area() / 200) << "of " << part.area() << " pixels";
  EXPECT_GT(cv::countNonZero(diff.reshape(1) == 0), 3 * part.area() * 99 / 100);
  // Depth: the same surfaces at the same pixel centres, and along rays as PixelDirection says.
  int depth_close = 0;
  for (int r = 0; r < part.height; ++r) {
    for (int c = 0; c < part.width; ++c) {
      const float a = f.depth_m.at<float>(r, c), b = whole.depth_m.at<float>(r + part.y, c + part.x);
      depth_close += (std::isinf(a) && std::isinf(b)) || std::abs(a - b) < 1e-3f * b;
    }
  }
  EXPECT_GE(depth_close, part.area() * 99 / 100);
  ExpectDepthMatchesRays(world, window, f);
  // A window whose aspect is not the image's is refused.
  EXPECT_THROW(renderer.Render(world, window, part.width + 5, part.height), SimError);
}

TEST(RenderDepth, FreeCameraAtAModelCameraPoseRendersTheSameView) {
  World world = World::FromString(kScene, "scene.xml");
  OsmesaRenderer renderer;
  const int cam = world.CameraId("front");
  const Frame fixed = renderer.Render(world, cam, 160, 120);
  const Frame free = renderer.Render(world, FixedCameraView(world, cam), 160, 120);
  cv::Mat diff;
  cv::absdiff(fixed.bgr, free.bgr, diff);
  EXPECT_LT(MeanIntensity(diff), 0.5);  // float rounding of the camera frame may move an edge
  int far_apart = 0;
  for (int r = 0; r < 120; ++r) {
    for (int c = 0; c < 160; ++c) {
      const float a = fixed.depth_m.at<float>(r, c), b = free.depth_m.at<float>(r, c);
      if (!(a == b || std::abs(a - b) < 1e-3 * a)) ++far_apart;
    }
  }
  EXPECT_LT(far_apart, 160 * 120 / 100);
}

TEST(Render, ImageIsUprightAndBgr) {
  World world = World::FromString(kScene, "scene.xml");
  OsmesaRenderer renderer;
  const int cam = world.CameraId("front");
  const Frame f = renderer.Render(world, cam, 240, 200);
  ASSERT_EQ(f.bgr.type(), CV_8UC3);
  // Sky (infinitely far) in the top row, the floor close by in the bottom row.
  EXPECT_TRUE(std::isinf(f.depth_m.at<float>(0, 120)));
  EXPECT_LT(f.depth_m.at<float>(199, 120), 3.0f);
  const CameraView view = FixedCameraView(world, cam);
  const cv::Point red = Project(view, 240, 200, {1.7, 0.6, 0.5});   // red box's front face
  const cv::Point blue = Project(view, 240, 200, {2.0, -0.9, 0.5});  // blue ball's front
  ASSERT_TRUE(cv::Rect(0, 0, 240, 200).contains(red));
  ASSERT_TRUE(cv::Rect(0, 0, 240, 200).contains(blue));
  // The red box is left of the centre (+y is image left) and the ball right of it.
  EXPECT_LT(red.x, 120);
  EXPECT_GT(blue.x, 120);
  const cv::Vec3b r = f.bgr.at<cv::Vec3b>(red), b = f.bgr.at<cv::Vec3b>(blue);
  EXPECT_GT(r[2], r[0] + 60) << r;  // channel 2 is red in BGR
  EXPECT_GT(b[0], b[2] + 60) << b;
}

TEST(Render, SameStateGivesIdenticalBytesAlsoInASecondRenderer) {
  World world = World::FromString(kScene, "scene.xml");
  OsmesaRenderer a;
  RenderOptions shadows;
  shadows.shadows = true;
  const Frame first = a.Render(world, "front", 240, 200, shadows);
  const Frame again = a.Render(world, "front", 240, 200, shadows);
  EXPECT_TRUE(SameBytes(first.bgr, again.bgr));
  EXPECT_TRUE(SameBytes(first.depth_m, again.depth_m));
  OsmesaRenderer b;
  const Frame other = b.Render(world, "front", 240, 200, shadows);
  EXPECT_TRUE(SameBytes(first.bgr, other.bgr));
  EXPECT_TRUE(SameBytes(first.depth_m, other.depth_m));
  // Interleaving renderers in one thread must not disturb either.
  const Frame back = a.Render(world, "front", 240, 200, shadows);
  EXPECT_TRUE(SameBytes(first.bgr, back.bgr));
}

TEST(Render, SeveralCamerasSizesAndWorldsWithOneRenderer) {
  World world = World::FromString(kScene, "scene.xml");
  OsmesaRenderer renderer;
  const Frame small = renderer.Render(world, "front", 64, 48);
  const Frame top = renderer.Render(world, "top", 240, 200);
  const Frame large = renderer.Render(world, "front", 400, 300);  // grows the offscreen buffer
  EXPECT_EQ(small.bgr.size(), cv::Size(64, 48));
  EXPECT_EQ(top.bgr.size(), cv::Size(240, 200));
  EXPECT_EQ(large.bgr.size(), cv::Size(400, 300));
  MaybeSave("top", top);
  // From the top camera the floor is 5 m below the centre pixel's ray.
  EXPECT_NEAR(top.depth_m.at<float>(100, 120), 5.0f, 0.01f);
  EXPECT_TRUE(SameBytes(small.bgr, renderer.Render(world, "front", 64, 48).bgr));
  // A different model: the renderer rebuilds its context and sees the new scene.
  World other = World::FromString(R"(
<mujoco><worldbody><light pos="0 0 3"/>
  <geom type="box" pos="0 0 -1" size="3 3 0.1" rgba="0 1 0 1"/>
  <camera name="down" pos="0 0 1" xyaxes="1 0 0 0 1 0"/>
</worldbody></mujoco>)",
                                  "other.xml");
  const Frame down = renderer.Render(other, "down", 32, 32);
  EXPECT_NEAR(down.depth_m.at<float>(16, 16), 1.9f, 2e-3f);
  const cv::Vec3b g = down.bgr.at<cv::Vec3b>(16, 16);
  EXPECT_GT(g[1], g[0] + 50);
  EXPECT_GT(g[1], g[2] + 50);
  // And back to the first world.
  EXPECT_TRUE(SameBytes(small.bgr, renderer.Render(world, "front", 64, 48).bgr));
}

TEST(Render, ShadowsOnAndOffDiffer) {
  World world = World::FromString(kScene, "scene.xml");
  OsmesaRenderer renderer;
  RenderOptions on, off;
  on.shadows = true;
  off.shadows = false;
  const Frame a = renderer.Render(world, "front", 240, 200, on);
  const Frame b = renderer.Render(world, "front", 240, 200, off);
  MaybeSave("front_shadows", a);
  cv::Mat diff;
  cv::absdiff(a.bgr, b.bgr, diff);
  EXPECT_GT(cv::countNonZero(diff.reshape(1)), 500);
  // The pole and the ball darken the floor where their shadows fall.
  int darker = 0;
  for (int r = 0; r < a.bgr.rows; ++r) {
    for (int c = 0; c < a.bgr.cols; ++c) {
      const cv::Vec3b p = a.bgr.at<cv::Vec3b>(r, c), q = b.bgr.at<cv::Vec3b>(r, c);
      darker += p[0] + p[1] + p[2] + 60 < q[0] + q[1] + q[2];
    }
  }
  EXPECT_GT(darker, 50);
  EXPECT_TRUE(SameBytes(a.depth_m, b.depth_m));
}

TEST(Render, UnknownCameraIsASimError) {
  World world = World::FromString(kScene, "scene.xml");
  OsmesaRenderer renderer;
  try {
    renderer.Render(world, 7, 64, 48);
    FAIL() << "no SimError";
  } catch (const SimError& e) {
    EXPECT_STREQ(e.what(), "scene.xml: no camera with id 7 (the model has 2)");
  }
  EXPECT_THROW(renderer.Render(world, -1, 64, 48), SimError);
  EXPECT_THROW(renderer.Render(world, "rear", 64, 48), SimError);
  EXPECT_THROW(renderer.Render(world, "front", 0, 48), SimError);
  CameraView bad;
  bad.forward = {0, 0, 1};
  bad.up = {0, 0, 1};  // parallel to forward
  EXPECT_THROW(renderer.Render(world, bad, 64, 48), SimError);
  // The renderer still works after the errors.
  EXPECT_EQ(renderer.Render(world, "front", 64, 48).bgr.size(), cv::Size(64, 48));
}

TEST(Render, RgbOrDepthAlone) {
  World world = World::FromString(kScene, "scene.xml");
  auto renderer = MakeRenderer();
  EXPECT_EQ(renderer->backend(), "osmesa");
  RenderOptions rgb_only;
  rgb_only.depth = false;
  const Frame a = renderer->Render(world, "front", 64, 48, rgb_only);
  EXPECT_FALSE(a.bgr.empty());
  EXPECT_TRUE(a.depth_m.empty());
  RenderOptions depth_only;
  depth_only.rgb = false;
  const Frame b = renderer->Render(world, "front", 64, 48, depth_only);
  EXPECT_TRUE(b.bgr.empty());
  EXPECT_FALSE(b.depth_m.empty());
}

TEST(Render, HeightFieldEditsReachTheRendererAfterUpload) {
  World world = World::FromString(test::kTerrainScene, "terrain.xml");
  OsmesaRenderer renderer;
  EXPECT_NEAR(renderer.Render(world, "down", 32, 32).depth_m.at<float>(16, 16), 3.0f, 2e-3f);
  // Raise the whole field to half its height (0.5 m): rays see it at once, the renderer after
  // the upload.
  mjModel* m = world.model();
  for (int i = 0; i < m->hfield_nrow[0] * m->hfield_ncol[0]; ++i) m->hfield_data[i] = 0.5f;
  EXPECT_NEAR(renderer.Render(world, "down", 32, 32).depth_m.at<float>(16, 16), 3.0f, 2e-3f);
  renderer.UploadHeightField(world, 0);
  EXPECT_NEAR(renderer.Render(world, "down", 32, 32).depth_m.at<float>(16, 16), 2.5f, 2e-3f);
  EXPECT_NEAR(CastRay(world, {0, 0, 3}, {0, 0, -1}, kDrawnGroups), 2.5, 1e-6);
  EXPECT_THROW(renderer.UploadHeightField(world, 3), SimError);
}

TEST(Light, AllOffWithBlackHeadlightAndNoSkyboxIsDark) {
  World world = World::FromString(kScene, "scene.xml");
  OsmesaRenderer renderer;
  const Frame lit = renderer.Render(world, "front", 240, 200);
  EXPECT_GT(MeanIntensity(lit.bgr), 60);
  const Lighting saved = GetLighting(world);
  SwitchOffAllLights(world);
  RenderOptions dark;
  dark.skybox = false;
  const Frame black = renderer.Render(world, "front", 240, 200, dark);
  MaybeSave("dark", black);
  EXPECT_LT(MeanIntensity(black.bgr), 2.0);
  // Lights back on: the same bytes as before.
  SetLighting(world, saved);
  EXPECT_TRUE(SameBytes(lit.bgr, renderer.Render(world, "front", 240, 200).bgr));
}

TEST(Light, NoActiveLightAtAllIsNotDark) {
  // The trap the black headlight avoids: MuJoCo adds ambient light when no light is active.
  World world = World::FromString(kScene, "scene.xml");
  OsmesaRenderer renderer;
  SwitchOffAllLights(world);
  LightState head = GetHeadlight(world);
  head.on = false;
  SetHeadlight(world, head);
  RenderOptions dark;
  dark.skybox = false;
  EXPECT_GT(MeanIntensity(renderer.Render(world, "front", 120, 100, dark).bgr), 10);
}

TEST(Light, DimmingOneLightDarkensTheImage) {
  World world = World::FromString(kScene, "scene.xml");
  OsmesaRenderer renderer;
  const double before = MeanIntensity(renderer.Render(world, "front", 120, 100).bgr);
  const int sun = world.LightId("sun");
  const LightState full = GetLight(world, sun);
  EXPECT_TRUE(full.on);
  EXPECT_FLOAT_EQ(full.diffuse[0], 0.8f);
  SetLight(world, sun, Scaled(full, 0.3));
  EXPECT_NEAR(GetLight(world, sun).diffuse[1], 0.24f, 1e-6);
  const double dimmed = MeanIntensity(renderer.Render(world, "front", 120, 100).bgr);
  SetLightOn(world, sun, false);
  const double off = MeanIntensity(renderer.Render(world, "front", 120, 100).bgr);
  EXPECT_LT(dimmed, before - 10);
  EXPECT_LT(off, dimmed);
  EXPECT_THROW(GetLight(world, 5), SimError);
  EXPECT_THROW(SetLight(world, sun, LightState{true, {-1, 0, 0}, {0, 0, 0}, {0, 0, 0}}), SimError);
  EXPECT_THROW(SetLighting(world, Lighting{}), SimError);
}

TEST(DepthPicture, NearWarmFarCoolNothingBlack) {
  cv::Mat depth(1, 4, CV_32FC1);
  depth.at<float>(0, 0) = 0.5f;
  depth.at<float>(0, 1) = 7.5f;
  depth.at<float>(0, 2) = std::numeric_limits<float>::infinity();
  depth.at<float>(0, 3) = 100.0f;  // clamped to far
  const cv::Mat pic = WriteDepthPicture(depth, 0.5, 7.5);
  ASSERT_EQ(pic.type(), CV_8UC3);
  const cv::Vec3b near = pic.at<cv::Vec3b>(0, 0), far = pic.at<cv::Vec3b>(0, 1);
  EXPECT_GT(near[2], near[0]);  // red
  EXPECT_GT(far[0], far[2]);    // blue
  EXPECT_EQ(pic.at<cv::Vec3b>(0, 2), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(pic.at<cv::Vec3b>(0, 3), far);
  EXPECT_THROW(WriteDepthPicture(depth, 2, 1), SimError);
  EXPECT_THROW(WriteDepthPicture(cv::Mat(2, 2, CV_8UC1), 0, 1), SimError);
}

}  // namespace
}  // namespace ratsim::sim
