#include "sample/sample_sequence.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "ratsim/geometry/angles.h"
#include "ratslam/image.h"
#include "ratslam/io/params_json.h"
#include "ratslam/params.h"
#include "ratslam/view_templates.h"
#include "ratslam/visual_odometry.h"

namespace fs = std::filesystem;

namespace {

using ratsim::geometry::kPi;

fs::path TempDir(const std::string& name) {
  // The process id keeps concurrent runs (several build folders, ctest -j) apart.
  const fs::path p = fs::temp_directory_path() /
                     ("ratsim_sample_test_" + std::to_string(static_cast<long>(::getpid())) + "_" + name);
  fs::remove_all(p);
  return p;
}

std::string ReadBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::map<std::string, std::string> ReadTree(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.is_regular_file()) files[fs::relative(e.path(), root).generic_string()] = ReadBytes(e.path());
  }
  return files;
}

std::vector<std::string> Lines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

cv::Mat Gray(const cv::Mat& bgr) {
  cv::Mat g;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  return g;
}

// Mean absolute grayscale difference (0-255) after blurring and shrinking to template scale.
double CoarseMad(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat sa, sb;
  cv::resize(Gray(a), sa, cv::Size(32, 32), 0, 0, cv::INTER_AREA);
  cv::resize(Gray(b), sb, cv::Size(32, 32), 0, 0, cv::INTER_AREA);
  cv::Mat d;
  cv::absdiff(sa, sb, d);
  return cv::mean(d)[0];
}

struct Pose {
  double t, x, y, yaw;
};

std::vector<Pose> ReadGroundTruth(const fs::path& p) {
  std::vector<Pose> poses;
  for (const std::string& l : Lines(p)) {
    if (l.empty() || l[0] == '#') continue;
    std::istringstream s(l);
    double t, x, y, z, qx, qy, qz, qw;
    s >> t >> x >> y >> z >> qx >> qy >> qz >> qw;
    poses.push_back({t, x, y, 2 * std::atan2(qz, qw)});
  }
  return poses;
}

// One default sample (2 laps), written once for the tests that only read it.
class DefaultSample : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(TempDir("default"));
    const auto t0 = std::chrono::steady_clock::now();
    seq_ = new ratsim::SampleSequence(ratsim::WriteSample(ratsim::SampleOptions{}, *dir_));
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("[ sample  ] %d frames written in %.2f s\n", seq_->frames, s);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete seq_;
  }
  static cv::Mat Frame(int i) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", i);
    return cv::imread((*dir_ / "images" / name).string(), cv::IMREAD_UNCHANGED);
  }
  static fs::path* dir_;
  static ratsim::SampleSequence* seq_;

 public:
  // The checks of the written default sample (2 laps), one test so that it is written once per
  // process (ctest runs every test in its own process).
  static void WritesTheFilesAndNothingElse();
  static void FrameCountMatchesRouteAndSpeed();
  static void GroundTruthIsTumWithUnitQuaternionsAndIncreasingTime();
  static void OdometryHasOneRowPerFrameAndFollowsTheRoute();
  static void SamePlaceOnTheNextLapLooksAlikeAndOtherPlacesDoNot();
  static void ConsecutiveFramesLookAlike();
  static void ParamsJsonLoadsOverTheAerialPreset();
  static void VisualOdometryWithTheGainsFollowsTheSequence();
};
fs::path* DefaultSample::dir_ = nullptr;
ratsim::SampleSequence* DefaultSample::seq_ = nullptr;

void DefaultSample::WritesTheFilesAndNothingElse() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(*dir_)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"README.txt", "groundtruth.txt", "images",
                                             "odometry.csv", "params.json"}));
  int images = 0;
  for (const auto& e : fs::directory_iterator(*dir_ / "images")) images += e.path().extension() == ".png";
  EXPECT_EQ(images, seq_->frames);
  const cv::Mat f = Frame(0);
  ASSERT_FALSE(f.empty());
  EXPECT_EQ(f.type(), CV_8UC3);
  EXPECT_EQ(f.cols, 240);
  EXPECT_EQ(f.rows, 200);
}

void DefaultSample::FrameCountMatchesRouteAndSpeed() {
  const ratsim::SampleOptions o;
  EXPECT_GT(seq_->lap_length_m, 100);
  EXPECT_LT(seq_->lap_length_m, 150);
  EXPECT_DOUBLE_EQ(seq_->route_length_m, o.laps * seq_->lap_length_m);
  const double expected = o.laps * seq_->lap_length_m / (o.speed_m_per_s / o.frame_rate_hz);
  EXPECT_NEAR(seq_->frames, expected, 0.08 * expected);
}

void DefaultSample::GroundTruthIsTumWithUnitQuaternionsAndIncreasingTime() {
  const std::vector<std::string> lines = Lines(*dir_ / "groundtruth.txt");
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0][0], '#');
  EXPECT_EQ(static_cast<int>(lines.size()) - 1, seq_->frames);
  double last_t = -1;
  for (size_t i = 1; i < lines.size(); ++i) {
    std::istringstream s(lines[i]);
    double v[8];
    for (double& x : v) ASSERT_TRUE(s >> x) << lines[i];
    EXPECT_GT(v[0], last_t);
    last_t = v[0];
    EXPECT_NEAR(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7], 1.0, 1e-6);
    EXPECT_LT(std::abs(v[1]), 25.0);  // inside the arena
    EXPECT_LT(std::abs(v[2]), 20.0);
  }
}

void DefaultSample::OdometryHasOneRowPerFrameAndFollowsTheRoute() {
  const std::vector<std::string> lines = Lines(*dir_ / "odometry.csv");
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0], "timestamp_s,translation_m,rotation_rad");
  ASSERT_EQ(static_cast<int>(lines.size()) - 1, seq_->frames);
  double dist = 0, turn = 0;
  for (size_t i = 1; i < lines.size(); ++i) {
    double t, tr, rot;
    ASSERT_EQ(std::sscanf(lines[i].c_str(), "%lf,%lf,%lf", &t, &tr, &rot), 3) << lines[i];
    if (i == 1) {
      EXPECT_EQ(tr, 0);
      EXPECT_EQ(rot, 0);
    }
    dist += tr;
    turn += rot;
  }
  // Counter-clockwise laps; the last frame is a little short of the end of the last lap.
  EXPECT_NEAR(dist, seq_->route_length_m, 0.03 * seq_->route_length_m);
  EXPECT_NEAR(turn, 2 * kPi * ratsim::SampleOptions{}.laps, 0.3);
}

void DefaultSample::SamePlaceOnTheNextLapLooksAlikeAndOtherPlacesDoNot() {
  const std::vector<Pose> gt = ReadGroundTruth(*dir_ / "groundtruth.txt");
  const int n = static_cast<int>(gt.size());
  const int lap = static_cast<int>(std::lround(seq_->lap_length_m / 0.4));  // frames per lap
  ratslam::ViewTemplates vt(ratslam::AerialPreset().templates);
  double worst_same = 0, best_other = 1e9;
  int checked = 0;
  for (int i = 5; i < lap - 60; i += 23) {
    // Nearest frame on lap 2 by position.
    int j = -1;
    double best = 1e9;
    for (int k = lap / 2; k < n; ++k) {
      if (k - i < lap / 2) continue;
      const double d = std::hypot(gt[k].x - gt[i].x, gt[k].y - gt[i].y);
      if (d < best) best = d, j = k;
    }
    ASSERT_GE(j, 0);
    ASSERT_LT(best, 1.0);
    const int far = i + 50;  // 50 frames ~ 20 m further along the route
    const cv::Mat a = Frame(i), b = Frame(j), c = Frame(far);
    const double same = CoarseMad(a, b), other = CoarseMad(a, c);
    const auto pa = vt.Prepare(ratslam::ToGray(a, 240, 200));
    const double d_same = vt.Difference(pa, vt.Prepare(ratslam::ToGray(b, 240, 200)));
    const double d_other = vt.Difference(pa, vt.Prepare(ratslam::ToGray(c, 240, 200)));
    std::printf("[ places  ] frame %3d vs lap-2 frame %3d (%.2f m): MAD %5.1f D %.3f | vs %3d: MAD %5.1f D %.3f\n",
                i, j, best, same, d_same, far, other, d_other);
    worst_same = std::max(worst_same, d_same);
    best_other = std::min(best_other, d_other);
    EXPECT_LT(same, 15.0);
    EXPECT_GT(other, 2.0 * same);
    EXPECT_GT(d_other, 1.5 * d_same);
    ++checked;
  }
  EXPECT_GE(checked, 8);
  // Recall on lap 2 at the aerial preset's threshold; places 20 m apart are told apart.
  EXPECT_LT(worst_same, ratslam::AerialPreset().templates.default_threshold);
  EXPECT_GT(best_other, ratslam::AerialPreset().templates.default_threshold);
}

void DefaultSample::ConsecutiveFramesLookAlike() {
  ratslam::ViewTemplates vt(ratslam::AerialPreset().templates);
  double worst = 0;
  for (int i = 0; i + 1 < seq_->frames; i += 7) {
    const double d = vt.Difference(vt.Prepare(ratslam::ToGray(Frame(i), 240, 200)),
                                   vt.Prepare(ratslam::ToGray(Frame(i + 1), 240, 200)));
    worst = std::max(worst, d);
  }
  std::printf("[ frames  ] worst consecutive-frame D %.3f\n", worst);
  EXPECT_LT(worst, ratslam::AerialPreset().templates.default_threshold);
}

void DefaultSample::ParamsJsonLoadsOverTheAerialPreset() {
  ratslam::PipelineParams p = ratslam::AerialPreset();
  std::ifstream in(*dir_ / "params.json");
  ratslam::ApplyJson(nlohmann::json::parse(in), &p, "params.json");
  EXPECT_NEAR(p.odometry.yaw_gain_deg_per_px, seq_->yaw_gain_deg_per_px, 1e-8);
  EXPECT_NEAR(p.odometry.speed_gain_m_per_px, seq_->speed_gain_m_per_px, 1e-8);
  EXPECT_NEAR(p.odometry.patch_a_center_y, seq_->patch_a_center_y, 1e-8);
  EXPECT_NEAR(p.odometry.patch_b_center_y, seq_->patch_b_center_y, 1e-8);
  EXPECT_EQ(p.odometry.image_width_px, 240);
  EXPECT_EQ(p.odometry.image_height_px, 200);
  EXPECT_NO_THROW(ratslam::Validate(p));
  EXPECT_LT(p.odometry.patch_a_center_y, p.odometry.patch_b_center_y);
}

// Visual odometry with the sample's gains over the whole sequence: distance and turning.
void DefaultSample::VisualOdometryWithTheGainsFollowsTheSequence() {
  ratslam::PipelineParams p = ratslam::AerialPreset();
  std::ifstream in(*dir_ / "params.json");
  ratslam::ApplyJson(nlohmann::json::parse(in), &p, "params.json");
  ratslam::VisualOdometry vo(p.odometry);
  double dist = 0, turn = 0;
  for (int i = 0; i < seq_->frames; ++i) {
    const auto r = vo.Process(ratslam::ToGray(Frame(i), 240, 200));
    dist += r.odometry.translation_m;
    turn += r.odometry.rotation_rad;
  }
  std::printf("[ vo      ] distance %.1f m of %.1f, turning %.1f deg of %.1f\n", dist,
              seq_->route_length_m, turn * 180 / kPi, 360.0 * ratsim::SampleOptions{}.laps);
  EXPECT_NEAR(dist, seq_->route_length_m, 0.2 * seq_->route_length_m);
  EXPECT_NEAR(turn, 2 * kPi * ratsim::SampleOptions{}.laps, 0.2 * 2 * kPi * ratsim::SampleOptions{}.laps);
}

TEST_F(DefaultSample, WrittenSequence) {
  {
    SCOPED_TRACE("WritesTheFilesAndNothingElse");
    WritesTheFilesAndNothingElse();
  }
  {
    SCOPED_TRACE("FrameCountMatchesRouteAndSpeed");
    FrameCountMatchesRouteAndSpeed();
  }
  {
    SCOPED_TRACE("GroundTruthIsTumWithUnitQuaternionsAndIncreasingTime");
    GroundTruthIsTumWithUnitQuaternionsAndIncreasingTime();
  }
  {
    SCOPED_TRACE("OdometryHasOneRowPerFrameAndFollowsTheRoute");
    OdometryHasOneRowPerFrameAndFollowsTheRoute();
  }
  {
    SCOPED_TRACE("SamePlaceOnTheNextLapLooksAlikeAndOtherPlacesDoNot");
    SamePlaceOnTheNextLapLooksAlikeAndOtherPlacesDoNot();
  }
  {
    SCOPED_TRACE("ConsecutiveFramesLookAlike");
    ConsecutiveFramesLookAlike();
  }
  {
    SCOPED_TRACE("ParamsJsonLoadsOverTheAerialPreset");
    ParamsJsonLoadsOverTheAerialPreset();
  }
  {
    SCOPED_TRACE("VisualOdometryWithTheGainsFollowsTheSequence");
    VisualOdometryWithTheGainsFollowsTheSequence();
  }
}

TEST(SampleSequence, SameSeedGivesIdenticalFiles) {
  ratsim::SampleOptions o;
  o.laps = 1;
  o.width_px = 120;
  o.height_px = 100;
  const fs::path a = TempDir("same_a"), b = TempDir("same_b");
  const auto sa = ratsim::WriteSample(o, a);
  const auto sb = ratsim::WriteSample(o, b);
  EXPECT_EQ(sa.frames, sb.frames);
  const auto ta = ReadTree(a), tb = ReadTree(b);
  EXPECT_EQ(ta.size(), static_cast<size_t>(sa.frames) + 4);
  ASSERT_EQ(ta.size(), tb.size());
  for (const auto& [name, bytes] : ta) {
    ASSERT_TRUE(tb.count(name)) << name;
    EXPECT_TRUE(tb.at(name) == bytes) << name << " differs";
  }
  // Writing again into the same folder replaces the sample and leaves no staging folder.
  ratsim::WriteSample(o, a);
  EXPECT_EQ(ReadTree(a), ta);
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(SampleSequence, DifferentSeedGivesDifferentImages) {
  ratsim::SampleOptions o1, o2;
  o2.seed = 2;
  const double x = 0, y = -13, yaw = 0;
  const cv::Mat a = ratsim::RenderSampleFrame(o1, x, y, yaw), b = ratsim::RenderSampleFrame(o2, x, y, yaw);
  EXPECT_GT(CoarseMad(a, b), 5.0);
  // The trajectory's jitter differs too.
  const auto ta = ratsim::SampleTrajectory(o1), tb = ratsim::SampleTrajectory(o2);
  ASSERT_GT(ta.size(), 100u);
  ASSERT_GT(tb.size(), 100u);
  EXPECT_NE(ta[100].x_m, tb[100].x_m);
}

TEST(SampleSequence, RenderIsDeterministicAndSized) {
  ratsim::SampleOptions o;
  o.width_px = 160;
  o.height_px = 120;
  const cv::Mat a = ratsim::RenderSampleFrame(o, 3, -12.8, 0.1);
  const cv::Mat b = ratsim::RenderSampleFrame(o, 3, -12.8, 0.1);
  ASSERT_EQ(a.type(), CV_8UC3);
  EXPECT_EQ(a.cols, 160);
  EXPECT_EQ(a.rows, 120);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
}

TEST(SampleSequence, RenderTime) {
  const ratsim::SampleOptions o;
  const auto s0 = std::chrono::steady_clock::now();
  const ratsim::SampleRenderer renderer(o);
  const double setup_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - s0).count();
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  constexpr int kFrames = 40;
  cv::Mat f;
  for (int i = 0; i < kFrames; ++i) {
    const ratsim::SamplePose p = ratsim::SampleRoutePose(i * 2.7);
    renderer.Render(p.x_m, p.y_m, p.yaw_rad, &f);
    ASSERT_FALSE(f.empty());
    // The kept renderer draws what the one-off function draws.
    if (i == 7) {
      EXPECT_EQ(cv::norm(f, ratsim::RenderSampleFrame(o, p.x_m, p.y_m, p.yaw_rad), cv::NORM_INF), 0);
    }
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / kFrames;
  const double cpu_ms = 1000.0 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC / kFrames;
  std::printf("[ render  ] %.2f ms per 240x200 frame wall, %.2f ms CPU; world setup %.2f ms\n", ms, cpu_ms, setup_ms);
  RecordProperty("render_ms", std::to_string(ms));
}

// The gains in params.json against the camera: small pure rotations and forward steps, rendered
// at places all around the route, measured by the project's visual odometry.
TEST(SampleSequence, VisualOdometryGainsMatchTheCamera) {
  const ratsim::SampleOptions o;
  const ratsim::SampleSequence g = ratsim::SampleCameraGains(o);
  ratslam::VisualOdometryParams vp = ratslam::AerialPreset().odometry;
  vp.yaw_gain_deg_per_px = g.yaw_gain_deg_per_px;
  vp.speed_gain_m_per_px = g.speed_gain_m_per_px;
  vp.patch_a_center_y = g.patch_a_center_y;
  vp.patch_b_center_y = g.patch_b_center_y;
  const auto gray = [&](double x, double y, double yaw) {
    return ratslam::ToGray(ratsim::RenderSampleFrame(o, x, y, yaw), vp.image_width_px, vp.image_height_px);
  };
  const double rot = 2.0 * kPi / 180, step = 0.3;
  double sum_rot = 0, sum_step = 0;
  int n = 0;
  for (double s = 3; s < g.lap_length_m; s += 9.1, ++n) {
    const ratsim::SamplePose p = ratsim::SampleRoutePose(s);
    ratslam::VisualOdometry vo(vp);
    vo.Process(gray(p.x_m, p.y_m, p.yaw_rad));
    const auto r = vo.Process(gray(p.x_m, p.y_m, p.yaw_rad + rot));  // turn left (CCW)
    ratslam::VisualOdometry vo2(vp);
    vo2.Process(gray(p.x_m, p.y_m, p.yaw_rad));
    const auto f = vo2.Process(gray(p.x_m + step * std::cos(p.yaw_rad), p.y_m + step * std::sin(p.yaw_rad), p.yaw_rad));
    std::printf("[ vo gain ] s %5.1f: 2 deg -> %.2f deg, %.2f m; 0.30 m -> %.3f m, %.2f deg\n", s,
                r.odometry.rotation_rad * 180 / kPi, r.odometry.translation_m, f.odometry.translation_m,
                f.odometry.rotation_rad * 180 / kPi);
    EXPECT_NEAR(r.odometry.rotation_rad, rot, 0.3 * rot) << "at s = " << s;
    EXPECT_NEAR(r.odometry.translation_m, 0, 0.3 * step) << "at s = " << s;
    EXPECT_NEAR(f.odometry.translation_m, step, 0.3 * step) << "at s = " << s;
    EXPECT_NEAR(f.odometry.rotation_rad, 0, 0.3 * rot) << "at s = " << s;
    sum_rot += r.odometry.rotation_rad;
    sum_step += f.odometry.translation_m;
  }
  // On average closer still.
  EXPECT_NEAR(sum_rot / n, rot, 0.15 * rot);
  EXPECT_NEAR(sum_step / n, step, 0.15 * step);
}

TEST(SampleSequence, GainsFollowTheOptions) {
  ratsim::SampleOptions o;
  const auto g = ratsim::SampleCameraGains(o);
  // Yaw gain near 1/f at the centre (f = 120 px for 90 deg over 240 px), not far from FOV/width.
  EXPECT_NEAR(g.yaw_gain_deg_per_px, 180 / kPi / 120, 0.05);
  EXPECT_GT(g.yaw_gain_deg_per_px, 90.0 / 240);
  // The nominal step moves patch B by about 6 px (inside the +-10 px search).
  EXPECT_NEAR(o.speed_m_per_s / o.frame_rate_hz / g.speed_gain_formula_m_per_px, 6.0, 1.0);
  // The measured gain is not far from the centre-row formula's.
  EXPECT_NEAR(g.speed_gain_m_per_px, g.speed_gain_formula_m_per_px, 0.4 * g.speed_gain_formula_m_per_px);
  o.speed_m_per_s = 2;
  const auto slow = ratsim::SampleCameraGains(o);
  EXPECT_LT(slow.speed_gain_formula_m_per_px, g.speed_gain_formula_m_per_px);
  EXPECT_GT(slow.patch_b_center_y, g.patch_b_center_y);
}

TEST(SampleSequence, BadOptionsThrowAndWriteNothing) {
  const fs::path dir = TempDir("bad");
  ratsim::SampleOptions o;
  o.laps = 0;
  EXPECT_THROW(ratsim::WriteSample(o, dir), std::invalid_argument);
  o = {};
  o.width_px = 10;
  EXPECT_THROW(ratsim::WriteSample(o, dir), std::invalid_argument);
  o = {};
  o.frame_rate_hz = 0;
  EXPECT_THROW(ratsim::WriteSample(o, dir), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir));
  // A file where the folder should be.
  { std::ofstream(dir.string()) << "x"; }
  EXPECT_THROW(ratsim::WriteSample(ratsim::SampleOptions{}, dir), std::runtime_error);
  fs::remove_all(dir);
}

}  // namespace
