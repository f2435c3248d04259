#include "cli/render.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "common/errors.h"
#include "ratsim/geometry/angles.h"
#include "ratsim/sim/renderer.h"
#include "ratsim/sim/route.h"
#include "ratsim/sim/world.h"
#include "test_util.h"

namespace ratsim {
namespace {

namespace fs = std::filesystem;
using testing::ScratchDir;

// The route as the top view draws it (yellow, BGR 0 215 255) and its anti-aliased blends with a
// light background: not part of the world.
bool RouteOverlay(const cv::Vec3b& p) { return p[2] >= 200 && p[1] >= 170 && p[0] <= 200; }

// Share of the picture's central half (the town, for the suburb), route overlay left out, that
// differs from its most common colour (quantised to 16 levels per channel) by more than 24 levels
// in a channel. A view of the town has roads, roofs and lawns (0.314 at 400 px, seeds 0 and 1);
// the empty sky the top view showed before the fix scores 0.001.
double TexturedShare(const cv::Mat& bgr) {
  const cv::Mat centre = bgr(cv::Rect(bgr.cols / 4, bgr.rows / 4, bgr.cols / 2, bgr.rows / 2));
  auto key = [](const cv::Vec3b& p) { return (p[0] / 16) * 256 + (p[1] / 16) * 16 + p[2] / 16; };
  std::map<int, int> counts;
  int considered = 0;
  for (int r = 0; r < centre.rows; ++r) {
    for (int c = 0; c < centre.cols; ++c) {
      const cv::Vec3b p = centre.at<cv::Vec3b>(r, c);
      if (RouteOverlay(p)) continue;
      ++counts[key(p)];
      ++considered;
    }
  }
  int mode = 0, best = -1;
  for (const auto& [k, n] : counts) {
    if (n > best) best = n, mode = k;
  }
  const int m[3] = {(mode / 256) * 16 + 8, ((mode / 16) % 16) * 16 + 8, (mode % 16) * 16 + 8};
  int textured = 0;
  for (int r = 0; r < centre.rows; ++r) {
    for (int c = 0; c < centre.cols; ++c) {
      const cv::Vec3b p = centre.at<cv::Vec3b>(r, c);
      if (RouteOverlay(p)) continue;
      int diff = 0;
      for (int ch = 0; ch < 3; ++ch) diff = std::max(diff, std::abs(int(p[ch]) - m[ch]));
      if (diff > 24) ++textured;
    }
  }
  return considered > 0 ? double(textured) / double(considered) : 0;
}
constexpr double kMinTexturedShare = 0.2;

nlohmann::json Render(const std::string& world, const fs::path& out) {
  RenderOptions o;
  o.world = world;
  o.top_view_px = 200;
  RunFolder folder(out);
  auto j = RunRender(o, folder);
  folder.Commit();
  return j;
}

TEST(Render, LabWritesEveryCameraRangesAndTopView) {
  ScratchDir d;
  const auto j = Render("lab", d / "lab");
  const cv::Mat rgb = cv::imread((d / "lab" / "kinect.png").string());
  ASSERT_EQ(rgb.size(), cv::Size(640, 480));
  EXPECT_GT(cv::mean(rgb)[0], 20);  // lit, not black
  EXPECT_FALSE(cv::imread((d / "lab" / "kinect_depth.png").string()).empty());
  EXPECT_FALSE(cv::imread((d / "lab" / "ranges.png").string()).empty());
  EXPECT_EQ(cv::imread((d / "lab" / "top_view.png").string()).size(), cv::Size(200, 200));
  EXPECT_GT(j["geoms"].get<int>(), 0);
  // world.xml loads on its own: its textures are in the final folder, not the temporary one.
  EXPECT_NO_THROW(sim::World::FromFile(d / "lab" / "world.xml"));
}

TEST(Render, ParkHasTwoFisheyeCamerasAboveTheGround) {
  ScratchDir d;
  const auto j = Render("park", d / "park");
  for (const char* cam : {"camera_front", "camera_back"}) {
    const cv::Mat img = cv::imread((d / "park" / (std::string(cam) + ".png")).string());
    ASSERT_EQ(img.size(), cv::Size(240, 200)) << cam;
    // The corners lie outside the fisheye's image circle: black but for sensor noise.
    const cv::Vec3b corner = img.at<cv::Vec3b>(0, 0);
    EXPECT_LT(corner[0] + corner[1] + corner[2], 20);
    EXPECT_GT(cv::mean(img)[1], 40) << cam;
  }
  // Under way: the quadrotor has taken off.
  EXPECT_GT(j["vehicle"][2].get<double>(), 1.0);
}

// The suburb's tour is ~700 m across: seen at 50 degrees the camera sat beyond the world's far
// clipping plane, and the skybox (a sphere ~550 m round the camera) hid the ground anyway, so
// top_view.png showed the route on an empty sky for every seed.
TEST(Render, SuburbTopViewShowsTheWorldNotJustSky) {
  for (const std::uint64_t seed : {0, 1}) {
    ScratchDir d;
    RenderOptions o;
    o.world = "suburb";
    o.seed = seed;
    o.top_view_px = 400;
    RunFolder folder(d / "suburb");
    RunRender(o, folder);
    folder.Commit();
    const cv::Mat top = cv::imread((d / "suburb" / "top_view.png").string());
    ASSERT_EQ(top.size(), cv::Size(400, 400)) << "seed " << seed;
    const double share = TexturedShare(top);
    EXPECT_GT(share, kMinTexturedShare) << "seed " << seed;
  }
}

TEST(Render, TopViewCameraStaysBelowTheFarClippingPlane) {
  // Hand-made worlds with a far plane 40 x 10 = 400 m away.
  const std::string mjcf =
      "<mujoco><statistic extent=\"10\"/><visual><map zfar=\"40\"/></visual>"
      "<worldbody><geom type=\"plane\" size=\"500 500 1\"/></worldbody></mujoco>";
  const sim::World world = sim::World::FromString(mjcf);
  ASSERT_NEAR(sim::FarClip_m(world), 400, 1e-9);
  // A 20 m square: 29 m across with the margin, seen at 50 degrees from ~31 m.
  const sim::Route small({{0, 0, 0}, {20, 0, 0}, {20, 20, 0}, {0, 20, 0}}, {});
  const sim::CameraView near = TopViewCamera(small, world);
  EXPECT_DOUBLE_EQ(near.fovy_deg, 50);
  EXPECT_NEAR(near.pos_m[0], 10, 0.3);
  EXPECT_NEAR(near.pos_m[1], 10, 0.3);
  EXPECT_NEAR(near.pos_m[2], 0.5 * (20 * 1.25 + 4) / std::tan(25 * geometry::kPi / 180), 0.5);
  // 500 m square: 629 m across would need 674 m at 50 degrees; the camera stops at 0.8 x 400 m
  // and widens its view to still take in the whole span.
  const sim::Route large({{0, 0, 0}, {500, 0, 0}, {500, 500, 0}, {0, 500, 0}}, {});
  const sim::CameraView far = TopViewCamera(large, world);
  EXPECT_NEAR(far.pos_m[2], kTopViewMaxFarShare * 400, 1e-9);
  const double seen_m = 2 * far.pos_m[2] * std::tan(0.5 * far.fovy_deg * geometry::kPi / 180);
  EXPECT_NEAR(seen_m, 500 * 1.25 + 4, 0.5);
  EXPECT_GT(far.fovy_deg, 50);
}

TEST(Render, UnknownWorldIsAnInputError) {
  ScratchDir d;
  EXPECT_THROW(Render("atlantis", d / "x"), InputError);
  EXPECT_FALSE(fs::exists(d / "x"));
}

}  // namespace
}  // namespace ratsim
