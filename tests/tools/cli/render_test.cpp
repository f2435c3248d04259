#include "cli/render.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "common/errors.h"
#include "ratsim/sim/world.h"
#include "test_util.h"

namespace ratsim {
namespace {

namespace fs = std::filesystem;
using testing::ScratchDir;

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

TEST(Render, UnknownWorldIsAnInputError) {
  ScratchDir d;
  EXPECT_THROW(Render("atlantis", d / "x"), InputError);
  EXPECT_FALSE(fs::exists(d / "x"));
}

}  // namespace
}  // namespace ratsim
