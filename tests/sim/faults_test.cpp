#include "ratsim/sim/faults.h"

#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>

#include <opencv2/core/utility.hpp>

namespace ratsim::sim {
namespace {

// Long-run share of frames lost by a Gilbert-Elliott link (stationary distribution of the chain).
double ExpectedDropRate(const RadioLinkConfig& c, bool blocked) {
  auto s = [&](double p) { return std::min(1.0, p * c.interference); };
  const double enter = s(blocked ? c.enter_bad_blocked : c.enter_bad_clear);
  const double leave = c.leave_bad;
  const double bad = enter / (enter + leave);
  return (1 - bad) * s(c.drop_good) + bad * s(c.drop_bad);
}

double MeasuredRate(RadioLink& link, bool blocked, int frames, bool count_degraded) {
  int lost = 0;
  for (int i = 0; i < frames; ++i) {
    const FrameFault f = link.Next(blocked, {});
    lost += f == FrameFault::kDropped || (count_degraded && f != FrameFault::kNone);
  }
  return double(lost) / frames;
}

TEST(RadioLink, MeasuredDropRateMatchesItsSetting) {
  RadioLinkConfig c;
  for (bool blocked : {false, true}) {
    RadioLink link(c, 42);
    EXPECT_NEAR(MeasuredRate(link, blocked, 200000, false), ExpectedDropRate(c, blocked), 0.01)
        << "blocked " << blocked;
  }
  // Blocking the line of sight raises the loss rate a lot.
  EXPECT_GT(ExpectedDropRate(c, true), 5 * ExpectedDropRate(c, false));
}

TEST(RadioLink, InterferenceKnobReachesDatasetTwo) {
  // Milford et al. 2011's dataset 2: about 30 % unusable (dropped or degraded) frames on a flight
  // whose line of sight is blocked (under trees, behind buildings) in spells, a third of the time.
  auto unusable_share = [](double interference) {
    RadioLinkConfig c;
    c.interference = interference;
    RadioLink link(c, 7);
    int unusable = 0;
    const int n = 120000;
    for (int i = 0; i < n; ++i) unusable += link.Next(i % 120 < 40, {}) != FrameFault::kNone;
    return double(unusable) / n;
  };
  EXPECT_NEAR(unusable_share(1.0), 0.17, 0.03);
  EXPECT_NEAR(unusable_share(kDatasetTwoInterference), 0.30, 0.03);
}

TEST(RadioLink, SameSeedSameSequence) {
  RadioLink a({}, 3), b({}, 3), c({}, 4);
  int differ = 0;
  for (int i = 0; i < 5000; ++i) {
    const FrameFault fa = a.Next(i % 7 == 0, {}), fb = b.Next(i % 7 == 0, {});
    ASSERT_EQ(fa, fb);
    differ += fa != c.Next(i % 7 == 0, {});
  }
  EXPECT_GT(differ, 0);
}

TEST(RadioLink, LineOfSightIsBlockedByScenery) {
  World w = World::FromString(R"(
<mujoco><worldbody>
  <geom type="plane" size="50 50 0.1"/>
  <geom name="building" type="box" pos="10 0 5" size="1 5 5"/>
</worldbody></mujoco>)");
  RadioLinkConfig c;
  c.base_station_m = {20, 0, 2};
  RadioLink link(c, 1);
  EXPECT_TRUE(link.LineOfSightBlocked(w, {0, 0, 3}));
  EXPECT_FALSE(link.LineOfSightBlocked(w, {0, 0, 25}));   // over the roof
  EXPECT_FALSE(link.LineOfSightBlocked(w, {15, 0, 3}));   // past the building
  EXPECT_FALSE(link.LineOfSightBlocked(w, {0, 20, 3}));   // beside it
}

// An antenna on top of a mast: rays from below graze the mast's top on their way to it, which is
// not a blocked line of sight (before the clearance, a vehicle below the mast top was always cut
// off from the park's base station, and the link lost a third of the frames wherever it flew).
TEST(RadioLink, TheStationsOwnMastDoesNotBlock) {
  World w = World::FromString(R"(
<mujoco><worldbody>
  <geom type="plane" size="60 60 0.1"/>
  <geom name="mast" type="cylinder" pos="40 0 9" size="0.3 9"/>
  <geom name="grove" type="box" pos="20 20 6" size="3 3 6"/>
</worldbody></mujoco>)");
  RadioLinkConfig c;
  c.base_station_m = {40, 0, 18};  // the mast's top centre
  RadioLink link(c, 1);
  EXPECT_FALSE(link.LineOfSightBlocked(w, {0, 0, 3}));
  EXPECT_FALSE(link.LineOfSightBlocked(w, {37, 4, 3}));  // steeply below, beside the mast
  EXPECT_TRUE(link.LineOfSightBlocked(w, {0, 40, 3}));   // the grove is in the way
  c.station_clearance_m = 0;
  EXPECT_TRUE(RadioLink(c, 1).LineOfSightBlocked(w, {0, 0, 3}));
}

cv::Mat Gradient() {
  cv::Mat m(60, 80, CV_8UC3);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) m.at<cv::Vec3b>(y, x) = cv::Vec3b(3 * x, 4 * y, 100);
  return m;
}

TEST(FrameFaults, EachFaultDoesWhatItSays) {
  std::mt19937_64 rng(5);
  const cv::Mat previous = Gradient();
  cv::Mat current;
  cv::flip(previous, current, 1);

  cv::Mat frozen = current.clone();
  ApplyFrameFault(FrameFault::kFrozen, previous, &frozen, rng);
  EXPECT_EQ(cv::norm(frozen, previous, cv::NORM_INF), 0);

  cv::Mat none = current.clone();
  ApplyFrameFault(FrameFault::kNone, previous, &none, rng);
  EXPECT_EQ(cv::norm(none, current, cv::NORM_INF), 0);

  cv::Mat torn = current.clone();
  ApplyFrameFault(FrameFault::kTearing, previous, &torn, rng);
  EXPECT_EQ(cv::norm(torn.row(0), current.row(0), cv::NORM_INF), 0);  // top rows untouched
  // The bottom row is the previous frame's, shifted sideways: same pixels as a multiset.
  cv::Mat a, b;
  cv::sort(torn.row(59).reshape(1, 1), a, cv::SORT_EVERY_ROW);
  cv::sort(previous.row(59).reshape(1, 1), b, cv::SORT_EVERY_ROW);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);

  cv::Mat snow = current.clone();
  ApplyFrameFault(FrameFault::kSnow, previous, &snow, rng);
  // Snow is high-frequency: neighbouring pixels differ far more than in the scene.
  cv::Mat dx_scene, dx_snow;
  cv::absdiff(current.colRange(1, 80), current.colRange(0, 79), dx_scene);
  cv::absdiff(snow.colRange(1, 80), snow.colRange(0, 79), dx_snow);
  EXPECT_GT(cv::mean(dx_snow)[0], 10 * cv::mean(dx_scene)[0] + 20);

  cv::Mat bands = current.clone();
  ApplyFrameFault(FrameFault::kNoiseBands, previous, &bands, rng);
  int changed_rows = 0;
  for (int y = 0; y < 60; ++y) changed_rows += cv::norm(bands.row(y), current.row(y), cv::NORM_INF) > 0;
  EXPECT_GT(changed_rows, 2);
  EXPECT_LT(changed_rows, 60);

  cv::Mat shifted = current.clone();
  ApplyFrameFault(FrameFault::kColourShift, previous, &shifted, rng);
  EXPECT_GT(cv::norm(cv::mean(shifted) - cv::mean(current)), 3);
}

TEST(SensorNoise, DepthFollowsTheKinectModel) {
  DepthNoiseConfig c;
  c.missing_prob = 0.1;
  cv::Mat depth(200, 200, CV_32F, cv::Scalar(4.0f));
  depth.row(0).setTo(0.3f);  // too near
  depth.row(1).setTo(std::numeric_limits<float>::infinity());  // sky
  std::mt19937_64 rng(11);
  ApplyDepthNoise(c, &depth, rng);
  EXPECT_EQ(cv::countNonZero(depth.row(0)), 0);
  EXPECT_EQ(cv::countNonZero(depth.row(1)), 0);
  const cv::Mat body = depth.rowRange(2, 200);
  const cv::Mat returned = body > 0;
  const double share = double(cv::countNonZero(returned)) / body.total();
  EXPECT_NEAR(share, 0.9, 0.01);
  cv::Scalar mean, sd;
  cv::meanStdDev(body, mean, sd, returned);
  const double sigma = c.sigma_a_m + c.sigma_b_per_m * 3.5 * 3.5;
  EXPECT_NEAR(mean[0], 4.0, 0.002);
  EXPECT_NEAR(sd[0], sigma, 0.1 * sigma);
}

TEST(SensorNoise, RangesAndOdometry) {
  std::mt19937_64 rng(2);
  LaserScan scan;
  scan.ranges_m.assign(20000, 3.0);
  scan.status.assign(20000, RangeStatus::kHit);
  scan.status[0] = RangeStatus::kNoReturn;
  scan.ranges_m[0] = 8.0;
  ApplyLaserNoise({0.01, 0.01}, 8.0, &scan, rng);
  EXPECT_EQ(scan.ranges_m[0], 8.0);  // no-returns stay as they are
  int max_returns = 0;
  double sum = 0, sum2 = 0;
  int hits = 0;
  for (size_t i = 1; i < scan.ranges_m.size(); ++i) {
    if (scan.status[i] == RangeStatus::kNoReturn) {
      ++max_returns;
      EXPECT_EQ(scan.ranges_m[i], 8.0);
      continue;
    }
    sum += scan.ranges_m[i];
    sum2 += scan.ranges_m[i] * scan.ranges_m[i];
    ++hits;
  }
  EXPECT_NEAR(max_returns / 20000.0, 0.01, 0.003);
  const double mean = sum / hits;
  EXPECT_NEAR(mean, 3.0, 0.001);
  EXPECT_NEAR(std::sqrt(sum2 / hits - mean * mean), 0.01, 0.001);

  SonarReading sonar;
  sonar.ranges_m.assign(10000, 1.0);
  sonar.status.assign(10000, RangeStatus::kHit);
  ApplySonarNoise({0.02, 0.05}, 5.0, &sonar, rng);
  int misses = 0;
  for (size_t i = 0; i < sonar.ranges_m.size(); ++i) misses += sonar.ranges_m[i] == 5.0;
  EXPECT_NEAR(misses / 10000.0, 0.05, 0.01);

  // Odometry noise is unbiased and scales with its settings; the same seed repeats it.
  double t_sum = 0;
  std::mt19937_64 a(9), b(9);
  for (int i = 0; i < 10000; ++i) {
    double t = 0.5, r = 0.1, t2 = 0.5, r2 = 0.1;
    ApplyOdometryNoise({}, &t, &r, a);
    ApplyOdometryNoise({}, &t2, &r2, b);
    ASSERT_EQ(t, t2);
    ASSERT_EQ(r, r2);
    t_sum += t;
  }
  EXPECT_NEAR(t_sum / 10000, 0.5, 0.001);
}

TEST(SensorNoise, CameraExposureAndReadNoise) {
  cv::Mat img(100, 100, CV_8UC3, cv::Scalar(100, 100, 100));
  std::mt19937_64 rng(1);
  ApplyCameraNoise({0.5, 3.0}, &img, rng);
  cv::Scalar mean, sd;
  cv::meanStdDev(img.reshape(1), mean, sd);
  EXPECT_NEAR(mean[0], 50, 0.2);
  EXPECT_NEAR(sd[0], 3.0, 0.2);
}

}  // namespace
}  // namespace ratsim::sim

namespace ratsim::sim {
namespace {

// Without read noise the camera model is gain and rounding to the nearest level, halves away
// from zero, clamped to 0..255: every level times 1.5 (odd levels land on .5) and times 0.3.
TEST(CameraNoise, GainRoundsHalvesUpAndSaturates) {
  cv::Mat levels(1, 256, CV_8UC3);
  for (int v = 0; v < 256; ++v) levels.at<cv::Vec3b>(0, v) = cv::Vec3b(v, v, v);
  for (double gain : {1.5, 0.3}) {
    cv::Mat img = levels.clone();
    std::mt19937_64 rng(3);
    CameraNoiseConfig c;
    c.exposure_gain = gain;
    c.read_noise_sigma = 0;
    ApplyCameraNoise(c, &img, rng);
    for (int v = 0; v < 256; ++v) {
      const double x = gain * v;
      const long expected = std::min(255L, std::lround(x));  // lround: halves away from zero
      ASSERT_EQ(img.at<cv::Vec3b>(0, v)[0], expected) << "level " << v << " gain " << gain;
    }
  }
}

}  // namespace
}  // namespace ratsim::sim

namespace ratsim::sim {
namespace {

// A 480x640 grey frame and depth picture with every per-row noise, under `threads` OpenCV threads.
std::pair<cv::Mat, cv::Mat> RowNoiseFrames(int threads, std::mt19937_64& rng) {
  const int before = cv::getNumThreads();
  cv::setNumThreads(threads);
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(100, 120, 140));
  cv::Mat depth(480, 640, CV_32F, cv::Scalar(2.0f));
  ApplyCameraNoise(CameraNoiseConfig{}, &img, rng, NoiseStreams::kRow);
  ApplyDepthNoise(DepthNoiseConfig{}, &depth, rng, NoiseStreams::kRow);
  cv::setNumThreads(before);
  return {img, depth};
}

// The image stream on OpenCV's threads (a stepping pass, then rows in parallel) against the one
// sequential pass it runs on one thread: the same bytes, on a depth picture where rows take
// different numbers of draws (pixels out of range draw nothing, missing returns one, the rest two).
TEST(ImageNoiseStream, OnSeveralThreadsIsTheSequentialStreamToTheByte) {
  cv::Mat bgr(480, 640, CV_8UC3), depth(480, 640, CV_32F);
  cv::RNG pattern(4);
  pattern.fill(bgr, cv::RNG::UNIFORM, 0, 256);
  pattern.fill(depth, cv::RNG::UNIFORM, 0.0, 6.0);  // a quarter under 0.5 m or over 4.5 m
  depth.rowRange(100, 140).setTo(std::numeric_limits<float>::infinity());
  DepthNoiseConfig d;
  d.missing_prob = 0.2;
  std::vector<cv::Mat> images, depths;
  std::vector<uint64_t> next_draw;
  const int before = cv::getNumThreads();
  for (int threads : {1, 2, 8}) {
    cv::setNumThreads(threads);
    std::mt19937_64 rng(21);
    images.push_back(bgr.clone());
    depths.push_back(depth.clone());
    ApplyCameraNoise(CameraNoiseConfig{}, &images.back(), rng);
    ApplyDepthNoise(d, &depths.back(), rng);
    next_draw.push_back(rng());
  }
  cv::setNumThreads(before);
  ASSERT_GT(cv::norm(images[0], bgr, cv::NORM_L1), 0);  // noise was added
  for (size_t k = 1; k < images.size(); ++k) {
    EXPECT_EQ(cv::norm(images[0], images[k], cv::NORM_INF), 0) << k;
    EXPECT_EQ(std::memcmp(depths[0].data, depths[k].data, depths[0].total() * sizeof(float)), 0) << k;
    EXPECT_EQ(next_draw[0], next_draw[k]) << k;
  }
}

TEST(RowNoiseStreams, SameBytesForAnyThreadCountAndSeedDifferentForAnother) {
  std::mt19937_64 a(5), b(5), c(5), other(6);
  const auto one = RowNoiseFrames(1, a), two = RowNoiseFrames(2, b), eight = RowNoiseFrames(8, c);
  EXPECT_EQ(cv::norm(one.first, two.first, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(one.first, eight.first, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(one.second, two.second, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(one.second, eight.second, cv::NORM_INF), 0);
  const auto seed6 = RowNoiseFrames(2, other);
  EXPECT_GT(cv::norm(one.first, seed6.first, cv::NORM_L1), 0);
}

// The engine gives one value per image either way, so later draws (depth, laser, the next frame)
// are the same with either stream layout.
TEST(RowNoiseStreams, DrawAsMuchFromTheEngineAsTheImageStream) {
  for (NoiseStreams s : {NoiseStreams::kImage, NoiseStreams::kRow}) {
    std::mt19937_64 rng(9), reference(9);
    cv::Mat img(37, 53, CV_8UC3, cv::Scalar::all(50));
    cv::Mat depth(37, 53, CV_32F, cv::Scalar(1.0f));
    ApplyCameraNoise({}, &img, rng, s);
    ApplyDepthNoise({}, &depth, rng, s);
    reference.discard(2);
    EXPECT_EQ(rng(), reference()) << NoiseStreamsName(s);
  }
}

// Each row's stream has the model's statistics, and neighbouring rows are not the same noise.
TEST(RowNoiseStreams, KeepTheNoiseModelAndRowsAreUncorrelated) {
  std::mt19937_64 rng(3);
  const auto [img, depth] = RowNoiseFrames(2, rng);
  cv::Mat blue;
  cv::extractChannel(img, blue, 0);
  cv::Scalar mean, sd;
  cv::meanStdDev(blue, mean, sd);
  EXPECT_NEAR(mean[0], 100, 0.05);
  EXPECT_NEAR(sd[0], CameraNoiseConfig{}.read_noise_sigma, 0.05);
  // Correlation of each row's blue noise with the next row's, over the frame.
  cv::Mat b;
  blue.convertTo(b, CV_64F, 1, -100);
  const double corr = b.rowRange(0, 479).dot(b.rowRange(1, 480)) / b.rowRange(0, 479).dot(b.rowRange(0, 479));
  EXPECT_LT(std::abs(corr), 0.01);
  const cv::Mat returned = depth > 0;
  EXPECT_NEAR(double(cv::countNonZero(returned)) / depth.total(), 1 - DepthNoiseConfig{}.missing_prob, 0.002);
  cv::meanStdDev(depth, mean, sd, returned);
  const DepthNoiseConfig d;
  const double sigma = d.sigma_a_m + d.sigma_b_per_m * 1.5 * 1.5;
  EXPECT_NEAR(mean[0], 2.0, 1e-4);
  EXPECT_NEAR(sd[0], sigma, 0.02 * sigma);
}

}  // namespace
}  // namespace ratsim::sim
