// Camera effects on hand-made images (lens falloff, exposure lag, JPEG, analog video) and on a
// rendered moving edge (motion blur through the sensor suite).
#include "ratsim/sim/camera_effects.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <opencv2/core.hpp>

#include "link_faults.h"
#include "ratsim/geometry/angles.h"
#include "sensor_suite.h"

namespace ratsim::sim {
namespace {

double Cos4(double theta) { return std::pow(std::cos(theta), 4); }

TEST(Vignetting, PinholeCornersDarkenByCosToTheFourth) {
  const int w = 240, h = 200;
  const double f = 100;
  const cv::Mat full = VignetteGain(w, h, f, false, 1.0);
  const double corner_theta = std::atan(std::hypot(119.5, 99.5) / f);
  EXPECT_NEAR(full.at<float>(0, 0), Cos4(corner_theta), 1e-6);
  EXPECT_NEAR(full.at<float>(h - 1, w - 1), Cos4(corner_theta), 1e-6);
  EXPECT_NEAR(full.at<float>(100, 120), Cos4(std::atan(std::hypot(0.5, 0.5) / f)), 1e-6);
  // Strength scales the darkening, not the gain.
  const cv::Mat half = VignetteGain(w, h, f, false, 0.5);
  EXPECT_NEAR(half.at<float>(0, 0), 1 - 0.5 * (1 - Cos4(corner_theta)), 1e-6);
}

TEST(Vignetting, FisheyeUsesTheEquidistantAngle) {
  const double f = 80;
  const cv::Mat g = VignetteGain(240, 200, f, true, 1.0);
  EXPECT_NEAR(g.at<float>(100, 239), Cos4(119.5 / f), 1e-6);
}

TEST(Vignetting, AUniformImageKeepsItsCentreAndLosesItsCorners) {
  cv::Mat linear(200, 240, CV_32FC3, cv::Scalar(200, 200, 200));
  const cv::Mat gain = VignetteGain(240, 200, 100, false, 1.0);
  ApplyLensGain(gain, &linear);
  const cv::Mat out = ExposeFrame(linear, 1.0);
  EXPECT_EQ(out.at<cv::Vec3b>(100, 120)[1], 200);
  const int expected = static_cast<int>(std::lround(200 * gain.at<float>(0, 0)));
  EXPECT_EQ(out.at<cv::Vec3b>(0, 0)[0], expected);
  EXPECT_LT(expected, 80);  // cos^4 of 57 deg: 0.09 ... the corner is dark
}

TEST(AutoExposure, FollowsAStepWithItsTimeConstantOneFrameLate) {
  AutoExposureConfig c;
  c.enabled = true;
  c.target_mean = 100;
  c.time_constant_s = 0.5;
  c.gain_min = 0.25;
  c.gain_max = 8;
  AutoExposure ae(c);
  const double dt = 0.01;
  int k = 0;
  for (; k < 10; ++k) EXPECT_DOUBLE_EQ(ae.GainFor(k * dt, 100), 1.0);  // settled at the start
  // The lights dim to a quarter: the first dark frame is still exposed for the bright scene.
  EXPECT_DOUBLE_EQ(ae.GainFor(k * dt, 25), 1.0);
  ++k;
  double g = 0;
  const int tau_frames = 50;
  for (int m = 1; m <= tau_frames; ++m, ++k) g = ae.GainFor(k * dt, 25);
  EXPECT_NEAR(g, 4 - 3 * std::exp(-1.0), 1e-9);  // 1 - 1/e of the way after one tau
  for (int m = 0; m < 3000; ++m, ++k) g = ae.GainFor(k * dt, 25);  // 30 tau
  EXPECT_NEAR(g, 4, 1e-9);
}

TEST(AutoExposure, GainStaysWithinItsLimits) {
  AutoExposureConfig c;
  c.enabled = true;
  c.gain_min = 0.5;
  c.gain_max = 3;
  const AutoExposure ae(c);
  EXPECT_EQ(ae.Desired(0), 3);      // black: wide open
  EXPECT_EQ(ae.Desired(1), 3);
  EXPECT_EQ(ae.Desired(255), 0.5);
  EXPECT_NEAR(ae.Desired(c.target_mean), 1, 1e-12);
}

// Detail at every scale: a gradient with a checker and thin lines on it.
cv::Mat TestPattern() {
  cv::Mat img(120, 160, CV_8UC3);
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const int checker = ((x / 8 + y / 8) % 2) * 60;
      const int line = (x % 13 == 0 || y % 11 == 0) ? 80 : 0;
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(x + checker), cv::saturate_cast<uchar>(y * 2 + line),
                                          cv::saturate_cast<uchar>(255 - x - checker));
    }
  }
  return img;
}

double MeanAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  const cv::Scalar m = cv::mean(d);
  return (m[0] + m[1] + m[2]) / 3;
}

TEST(Jpeg, LowerQualityLosesMore) {
  const cv::Mat original = TestPattern();
  double previous = -1, best = 0;
  for (int q : {100, 75, 40, 10}) {
    cv::Mat img = original.clone();
    ApplyJpeg(q, &img);
    ASSERT_EQ(img.size(), original.size());
    ASSERT_EQ(img.type(), CV_8UC3);
    const double err = MeanAbsDiff(img, original);
    EXPECT_GT(err, previous) << "quality " << q;
    if (q == 100) best = err;
    previous = err;
  }
  // Even quality 100 loses colour on 1-px lines (4:2:0 chroma), but quality 10 loses far more.
  EXPECT_GT(previous, 1.5 * best) << "quality 100: " << best << ", quality 10: " << previous;
}

TEST(AnalogVideo, LineJitterShiftsWholeRows) {
  const cv::Mat original = TestPattern();
  cv::Mat img = original.clone();
  AnalogVideoConfig c;
  c.enabled = true;
  c.noise_sigma = 0;
  c.chroma_bleed_px = 0;
  c.line_jitter_px = 1.0;
  std::mt19937_64 rng(3);
  ApplyAnalogVideo(c, &img, rng);
  int shifted = 0;
  for (int y = 0; y < img.rows; ++y) {
    // Each row is the original row moved by one whole shift, edges replicated.
    bool found = false;
    for (int s = -20; s <= 20 && !found; ++s) {
      bool same = true;
      for (int x = 0; x < img.cols && same; ++x) {
        same = img.at<cv::Vec3b>(y, x) == original.at<cv::Vec3b>(y, std::clamp(x - s, 0, img.cols - 1));
      }
      if (same) {
        found = true;
        if (s != 0) ++shifted;
      }
    }
    EXPECT_TRUE(found) << "row " << y;
  }
  // P(|N(0, 1)| >= 0.5) = 0.62 of 120 rows.
  EXPECT_GT(shifted, 50);
  EXPECT_LT(shifted, 100);
}

TEST(AnalogVideo, ChromaBleedsAcrossAColourEdgeWhileLumaStaysSharp) {
  // Left half green, right half magenta of nearly the same luma.
  cv::Mat img(16, 64, CV_8UC3);
  img.colRange(0, 32).setTo(cv::Scalar(60, 150, 60));
  img.colRange(32, 64).setTo(cv::Scalar(200, 90, 200));
  AnalogVideoConfig c;
  c.enabled = true;
  c.noise_sigma = 0;
  c.line_jitter_px = 0;
  c.chroma_bleed_px = 3;
  std::mt19937_64 rng(1);
  cv::Mat out = img.clone();
  ApplyAnalogVideo(c, &out, rng);
  // Four pixels left of the edge the colour has moved towards magenta (blue up), far away not.
  const cv::Vec3b near_edge = out.at<cv::Vec3b>(8, 28), far = out.at<cv::Vec3b>(8, 4);
  EXPECT_GT(near_edge[0], far[0] + 10);
  EXPECT_LE(std::abs(far[0] - 60), 2);
}

TEST(AnalogVideo, SameSeedSameBytesOtherSeedOtherBytes) {
  const cv::Mat original = TestPattern();
  const AnalogVideoConfig c{true, 4, 2, 0.7};
  auto run = [&](std::uint64_t seed) {
    cv::Mat img = original.clone();
    std::mt19937_64 rng(seed);
    ApplyAnalogVideo(c, &img, rng);
    return img;
  };
  const cv::Mat a = run(5), b = run(5), other = run(6);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(a, other, cv::NORM_INF), 0);
}

TEST(MotionBlur, SubFramesAreCentredOnTheFrame) {
  const std::vector<double> t = SubFrameOffsets_s({20, 4});
  ASSERT_EQ(t.size(), 4u);
  EXPECT_NEAR(t[0], -0.0075, 1e-15);
  EXPECT_NEAR(t[1], -0.0025, 1e-15);
  EXPECT_NEAR(t[2], 0.0025, 1e-15);
  EXPECT_NEAR(t[3], 0.0075, 1e-15);
}

TEST(MotionBlur, MovedViewTranslatesAndTurnsAtTheGivenRates) {
  CameraView v;
  v.pos_m = {1, 2, 3};
  v.forward = {1, 0, 0};
  v.up = {0, 0, 1};
  // 0.5 rad/s yaw (about world z) for 0.2 s: forward turns 0.1 rad to the left.
  const CameraView m = MovedView(v, {2, 0, -1}, {0, 0, 0.5}, 0.2);
  EXPECT_NEAR(m.pos_m[0], 1.4, 1e-12);
  EXPECT_NEAR(m.pos_m[2], 2.8, 1e-12);
  EXPECT_NEAR(m.forward[0], std::cos(0.1), 1e-12);
  EXPECT_NEAR(m.forward[1], std::sin(0.1), 1e-12);
  EXPECT_NEAR(m.up[2], 1, 1e-12);
  const CameraView back = MovedView(m, {2, 0, -1}, {0, 0, 0.5}, -0.2);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(back.pos_m[i], v.pos_m[i], 1e-12);
    EXPECT_NEAR(back.forward[i], v.forward[i], 1e-12);
  }
}

// A camera on a free body 1.9 m in front of a wall, white on its right half, black on its left.
constexpr char kEdgeWall[] = R"(
<mujoco>
  <visual><headlight ambient="1 1 1" diffuse="0 0 0" specular="0 0 0"/></visual>
  <worldbody>
    <geom type="box" pos="2 -1.5 1" size="0.1 1.5 3" rgba="1 1 1 1"/>
    <geom type="box" pos="2 1.5 1" size="0.1 1.5 3" rgba="0 0 0 1"/>
    <body name="rig" pos="0 0 1">
      <freejoint/>
      <geom type="sphere" size="0.05" group="3"/>
      <camera name="cam" xyaxes="0 -1 0 0 0 1" fovy="60"/>
    </body>
  </worldbody>
</mujoco>)";

// Columns of the middle row neither dark nor bright (within 10 % of either end).
int EdgeWidth_px(const cv::Mat& bgr) {
  int n = 0;
  for (int x = 0; x < bgr.cols; ++x) {
    const int g = bgr.at<cv::Vec3b>(bgr.rows / 2, x)[1];
    if (g > 25 && g < 230) ++n;
  }
  return n;
}

int RenderedEdgeWidth_px(double exposure_ms, double speed_m_per_s) {
  World world = World::FromString(kEdgeWall, "edge_wall.xml");
  world.data()->qvel[1] = speed_m_per_s;  // along world y: the image moves sideways
  mj_forward(world.model(), world.data());
  SimulationConfig config;
  CameraSpec cam;
  cam.name = "cam";
  cam.width_px = 96;
  cam.height_px = 64;
  cam.noise = {1.0, 0.0};
  cam.effects.motion_blur = {exposure_ms, 16};
  config.cameras = {cam};
  config.render_threads = 1;
  SensorSuite suite(world, config, std::nullopt, 1);
  LinkFaults faults(std::nullopt, 1, {}, 2, {{"cam", false}});
  SensorFrame f;
  suite.SampleCameras(world, RenderOptions{}, {FrameFault::kNone}, faults, &f);
  return EdgeWidth_px(f.cameras.at(0).bgr);
}

TEST(MotionBlur, AMovingEdgeWidensWithTheExposure) {
  // 10 m/s sideways at 1.9 m, f = 32 / tan 30 deg = 55.4 px: 0.29 px per ms of exposure; the
  // 16 sub-frames span 15/16 of it.
  const int still = RenderedEdgeWidth_px(0, 10);
  const int short_exposure = RenderedEdgeWidth_px(10, 10);
  const int long_exposure = RenderedEdgeWidth_px(30, 10);
  EXPECT_LE(still, 1);
  EXPECT_GT(short_exposure, still);
  EXPECT_GT(long_exposure, short_exposure);
  const double expected_px = 10 * 0.030 * (32 / std::tan(geometry::kPi / 6)) / 1.9 * 15 / 16;
  EXPECT_NEAR(long_exposure, 0.8 * expected_px, 2.0);  // the middle 80 % of a linear ramp
  // Standing still, a long exposure is the sharp image.
  EXPECT_LE(RenderedEdgeWidth_px(30, 0), 1);
}

}  // namespace
}  // namespace ratsim::sim
