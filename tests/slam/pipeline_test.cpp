#include "ratslam/angles.h"
#include "ratslam/pipeline.h"
#include "ratslam/serialization.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace ratslam {
namespace {

// Smooth seeded texture: uniform noise blurred heavily, stretched to the full range, so crops a
// few pixels apart overlap and still carry structure at the 32x32 template scale.
cv::Mat WorldTexture(unsigned seed, int width, int height, double sigma = 14) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 255);
  cv::Mat noise(height, width, CV_32F);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) noise.at<float>(y, x) = u(rng);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT);
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  cv::Mat out;
  noise.convertTo(out, CV_8U);
  return out;
}

// A closed path: the 240x200 crop window circles the texture centre, n frames per lap.
std::vector<cv::Mat> CirclePath(const cv::Mat& world, int n, double radius) {
  std::vector<cv::Mat> frames;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * kPi * i / n;
    const int cx = static_cast<int>(std::lround(world.cols / 2.0 + radius * std::cos(a)));
    const int cy = static_cast<int>(std::lround(world.rows / 2.0 + radius * std::sin(a)));
    frames.push_back(world(cv::Rect(cx - 120, cy - 100, 240, 200)).clone());
  }
  return frames;
}

cv::Mat Noise(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> byte(0, 255);
  cv::Mat out(200, 240, CV_8U);
  for (int i = 0; i < out.rows * out.cols; ++i) out.data[i] = static_cast<uint8_t>(byte(rng));
  return out;
}

FrameInput Input(const cv::Mat& image, double t, std::optional<Odometry> odometry = std::nullopt) {
  FrameInput in;
  in.image = image;
  in.timestamp_s = t;
  in.odometry = odometry;
  return in;
}

// A varied input sequence: a lap and a half, a corrupted frame, external odometry on a few frames.
std::vector<FrameInput> MixedSequence() {
  static const cv::Mat world = WorldTexture(5, 560, 480);
  const std::vector<cv::Mat> lap = CirclePath(world, 40, 90);
  std::vector<FrameInput> inputs;
  for (int i = 0; i < 60; ++i) {
    std::optional<Odometry> odo;
    if (i % 11 == 5) odo = Odometry{0.4, -0.05};
    inputs.push_back(Input(i == 17 ? cv::Mat(200, 240, CV_8U, cv::Scalar(0)) : lap[i % 40], 0.1 * i, odo));
  }
  return inputs;
}

std::string SaveBytes(const Pipeline& p) {
  std::ostringstream out;
  p.Save(out);
  return out.str();
}

// Bitwise equality of doubles (NaN equals NaN with the same bits).
bool Same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void ExpectSameResult(const FrameResult& a, const FrameResult& b) {
  const std::string at = "frame " + std::to_string(a.frame);
  EXPECT_EQ(a.frame, b.frame) << at;
  EXPECT_TRUE(Same(a.timestamp_s, b.timestamp_s)) << at;
  EXPECT_EQ(a.corrupted, b.corrupted) << at;
  EXPECT_TRUE(Same(a.frame_difference, b.frame_difference)) << at;
  EXPECT_EQ(a.vo_valid, b.vo_valid) << at;
  EXPECT_TRUE(Same(a.vo.translation_m, b.vo.translation_m)) << at;
  EXPECT_TRUE(Same(a.vo.rotation_rad, b.vo.rotation_rad)) << at;
  EXPECT_TRUE(Same(a.odometry.translation_m, b.odometry.translation_m)) << at;
  EXPECT_TRUE(Same(a.odometry.rotation_rad, b.odometry.rotation_rad)) << at;
  EXPECT_EQ(a.external_odometry, b.external_odometry) << at;
  EXPECT_EQ(a.view.id, b.view.id) << at;
  EXPECT_EQ(a.view.learnt, b.view.learnt) << at;
  EXPECT_EQ(a.view.corrupted, b.view.corrupted) << at;
  EXPECT_TRUE(Same(a.view.score, b.view.score)) << at;
  EXPECT_TRUE(Same(a.view.threshold, b.view.threshold)) << at;
  EXPECT_EQ(a.view.best_id, b.view.best_id) << at;
  EXPECT_EQ(a.view.shift_x_px, b.view.shift_x_px) << at;
  EXPECT_EQ(a.view.shift_y_px, b.view.shift_y_px) << at;
  EXPECT_TRUE(Same(a.view.frame_difference, b.view.frame_difference)) << at;
  EXPECT_TRUE(Same(a.pose_cells.x, b.pose_cells.x)) << at;
  EXPECT_TRUE(Same(a.pose_cells.y, b.pose_cells.y)) << at;
  EXPECT_TRUE(Same(a.pose_cells.th, b.pose_cells.th)) << at;
  EXPECT_EQ(a.experience_id, b.experience_id) << at;
  EXPECT_EQ(a.experience_created, b.experience_created) << at;
  EXPECT_TRUE(Same(a.map_x_m, b.map_x_m)) << at;
  EXPECT_TRUE(Same(a.map_y_m, b.map_y_m)) << at;
  EXPECT_TRUE(Same(a.map_th_rad, b.map_th_rad)) << at;
  EXPECT_EQ(a.templates, b.templates) << at;
  EXPECT_EQ(a.experiences, b.experiences) << at;
  EXPECT_EQ(a.links, b.links) << at;
}

TEST(Pipeline, SameInputGivesIdenticalOutput) {
  const std::vector<FrameInput> inputs = MixedSequence();
  Pipeline a(AerialPreset()), b(AerialPreset());
  int learnt = 0, corrupted = 0, external = 0;
  for (const FrameInput& in : inputs) {
    const FrameResult ra = a.Process(in), rb = b.Process(in);
    ExpectSameResult(ra, rb);
    learnt += ra.view.learnt;
    corrupted += ra.corrupted;
    external += ra.external_odometry;
  }
  // The sequence exercises the paths it claims to.
  EXPECT_GT(learnt, 2);
  EXPECT_EQ(corrupted, 1);
  EXPECT_EQ(external, 5);  // frames 5, 16, 27, 38, 49
  EXPECT_GT(a.experience_map().size(), 2);
  EXPECT_EQ(SaveBytes(a), SaveBytes(b));
}

TEST(Pipeline, SaveLoadContinuesBitIdentically) {
  const std::vector<FrameInput> inputs = MixedSequence();
  // The road preset a third time with a link budget of 3: relaxation passes span frames (the
  // budget cuts frames: asserted below), so the state is saved with a pass under way.
  for (const char* variant : {"aerial", "road", "road, link budget 3"}) {
    const std::string preset = std::string(variant).substr(0, std::string(variant).find(','));
    PipelineParams params = PresetByName(preset);
    if (preset != variant) params.experience_map.max_link_updates = 3;
    Pipeline whole(params);
    std::vector<FrameResult> expected;
    for (const FrameInput& in : inputs) expected.push_back(whole.Process(in));

    const size_t split = 31;
    Pipeline first(params);
    for (size_t i = 0; i < split; ++i) first.Process(inputs[i]);
    const std::string saved = SaveBytes(first);
    std::istringstream in(saved);
    Pipeline resumed = Pipeline::Load(in);
    EXPECT_EQ(SaveBytes(resumed), saved) << variant;
    EXPECT_EQ(resumed.frames(), static_cast<int64_t>(split));
    EXPECT_EQ(resumed.params().preset, preset);
    for (size_t i = split; i < inputs.size(); ++i) ExpectSameResult(resumed.Process(inputs[i]), expected[i]);
    EXPECT_EQ(SaveBytes(resumed), SaveBytes(whole)) << variant;
    if (preset != variant) {
      EXPECT_GT(whole.experience_map().relax_frames_limited(), 0) << "the budget never cut a frame";
    }
  }
}

TEST(Pipeline, LoadRejectsDamagedState) {
  Pipeline p(AerialPreset());
  for (const FrameInput& in : MixedSequence()) p.Process(in);
  const std::string saved = SaveBytes(p);
  std::istringstream truncated(saved.substr(0, saved.size() / 2));
  EXPECT_THROW(Pipeline::Load(truncated), std::runtime_error);
  std::istringstream garbage("not a map state at all");
  EXPECT_THROW(Pipeline::Load(garbage), std::runtime_error);
}

// Every section carries a CRC: a single flipped byte anywhere is an error naming the problem,
// never a silently different map (format 2 loaded 7 of 7 such flips).
TEST(Pipeline, LoadRejectsEverySingleByteFlip) {
  Pipeline p(AerialPreset());
  for (const FrameInput& in : MixedSequence()) p.Process(in);
  const std::string saved = SaveBytes(p);
  // Every byte of the first 4 KiB (magic, headers, parameters) and of the last 1 KiB, and one in
  // 61 of the rest (pose-cell activity is most of the file).
  int tried = 0;
  for (size_t i = 0; i < saved.size(); i += (i < 4096 || i + 1024 >= saved.size()) ? 1 : 61) {
    std::string damaged = saved;
    damaged[i] = static_cast<char>(damaged[i] ^ 0x10);
    std::istringstream in(damaged);
    try {
      Pipeline::Load(in);
      ADD_FAILURE() << "byte " << i << " of " << saved.size() << " flipped, and the state loaded";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("map state"), std::string::npos) << e.what();
    }
    ++tried;
  }
  EXPECT_GT(tried, 5000);
  // Appended bytes and a missing end are errors too.
  std::istringstream appended(saved + "x");
  EXPECT_THROW(Pipeline::Load(appended), std::runtime_error);
  std::istringstream cut(saved.substr(0, saved.size() - 1));
  EXPECT_THROW(Pipeline::Load(cut), std::runtime_error);
}

TEST(Pipeline, LoadNamesAnOlderFormat) {
  std::istringstream older(std::string("RATSLAM-STATE-2\n") + std::string(64, '\0'));
  try {
    Pipeline::Load(older);
    FAIL() << "format 2 loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("format 2"), std::string::npos) << e.what();
  }
}

// Found by fuzzing (tests/fuzz/map_state_fuzz.cpp): a length of 2 GiB in a small file made Load
// allocate it before finding the file too short. Lengths past the end of the data are rejected,
// inside a section whose CRC holds (a crafted file) as well as in a damaged one.
TEST(Pipeline, LoadRejectsALengthPastTheEndOfTheData) {
  std::ostringstream payload;
  BinaryWriter w(payload);
  w.Write<uint64_t>(uint64_t{1} << 31);
  w.Write<double>(1.0);
  std::istringstream in(payload.str());
  BinaryReader r(in);
  try {
    r.ReadVector<double>();
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("runs past the end"), std::string::npos) << e.what();
  }
  // A section header that claims 2^40 bytes in a file of a few: truncation, not an allocation.
  std::ostringstream file;
  WriteSection(file, "PARA", "x");
  std::string bytes = file.str();
  const uint64_t huge = uint64_t{1} << 40;
  bytes.replace(4, 8, reinterpret_cast<const char*>(&huge), 8);
  std::istringstream section(bytes);
  EXPECT_THROW(ReadSection(section, "PARA", "map state"), std::runtime_error);
}

TEST(Pipeline, CorruptedFramesAreFlaggedAndLearnNothing) {
  const cv::Mat world = WorldTexture(6, 560, 480);
  const std::vector<cv::Mat> lap = CirclePath(world, 40, 90);
  const cv::Mat bad[] = {cv::Mat(200, 240, CV_8U, cv::Scalar(0)),
                         cv::Mat(200, 240, CV_8U, cv::Scalar(255)), Noise(1)};
  const char* names[] = {"black", "white", "noise"};
  Pipeline p(AerialPreset());
  FrameResult last;
  int frame = 0;
  for (int i = 0; i < 6; ++i) last = p.Process(Input(lap[frame++], 0));
  for (int k = 0; k < 3; ++k) {
    const FrameResult r = p.Process(Input(bad[k], 0));
    EXPECT_TRUE(r.corrupted) << names[k];
    EXPECT_TRUE(r.view.corrupted) << names[k];
    EXPECT_EQ(r.view.id, -1) << names[k];
    EXPECT_FALSE(r.view.learnt) << names[k];
    EXPECT_FALSE(r.vo_valid) << names[k];
    EXPECT_FALSE(r.experience_created) << names[k];
    EXPECT_EQ(r.templates, last.templates) << names[k] << " must learn nothing";
    EXPECT_EQ(r.experiences, last.experiences) << names[k];
    EXPECT_EQ(r.links, last.links) << names[k];
    EXPECT_EQ(r.experience_id, last.experience_id) << names[k];
    EXPECT_EQ(p.templates().size(), last.templates);
    // The good frame after it is accepted and odometry resumes against the last good frame.
    const FrameResult next = p.Process(Input(lap[frame++], 0));
    EXPECT_FALSE(next.corrupted) << "after " << names[k];
    EXPECT_TRUE(next.vo_valid) << "after " << names[k];
    last = next;
  }
}

TEST(Pipeline, BGRAndOtherSizesAreAccepted) {
  const cv::Mat world = WorldTexture(7, 700, 600);
  Pipeline gray(AerialPreset()), colour(AerialPreset());
  cv::Mat big = world(cv::Rect(10, 10, 480, 400)).clone();
  cv::Mat bgr, bgra;
  cv::cvtColor(big, bgr, cv::COLOR_GRAY2BGR);
  cv::cvtColor(big, bgra, cv::COLOR_GRAY2BGRA);
  const FrameResult a = gray.Process(Input(big, 0));
  const FrameResult b = colour.Process(Input(bgr, 0));
  EXPECT_TRUE(a.view.learnt);
  EXPECT_EQ(colour.Process(Input(bgra, 0)).view.id, b.view.id);  // same scene, recalled
}

TEST(Pipeline, RepeatedPathRecallsTheFirstPass) {
  const cv::Mat world = WorldTexture(8, 600, 520);
  const int n = 60;
  const std::vector<cv::Mat> lap = CirclePath(world, n, 120);
  Pipeline p(AerialPreset());
  int first_pass_templates = 0, recalled = 0, learnt = 0, corrupted = 0;
  for (int pass = 0; pass < 2; ++pass) {
    for (int i = 0; i < n; ++i) {
      const FrameResult r = p.Process(Input(lap[i], 0));
      corrupted += r.corrupted;
      if (pass == 1) {
        if (r.view.learnt) ++learnt;
        if (!r.view.learnt && !r.corrupted) {
          ++recalled;
          EXPECT_LT(r.view.id, first_pass_templates) << "frame " << i << " recalled a second-pass template";
          // The template recalled was learnt near this place on the first pass.
          const int64_t learnt_at = p.templates().learnt_frame(r.view.id);
          const int64_t gap = std::abs(learnt_at - i);
          EXPECT_LE(std::min<int64_t>(gap, n - gap), 6) << "frame " << i;
        }
      }
    }
    if (pass == 0) first_pass_templates = p.templates().size();
  }
  EXPECT_EQ(corrupted, 0);
  EXPECT_GT(first_pass_templates, 3) << "the path must need several templates";
  EXPECT_LT(first_pass_templates, n / 2) << "consecutive frames must overlap";
  EXPECT_GE(recalled, n * 9 / 10) << "learnt " << learnt << " on the second pass";
  EXPECT_EQ(recalled + learnt, n);
}

TEST(Pipeline, ExternalOdometryReplacesVisualOdometry) {
  const cv::Mat world = WorldTexture(9, 560, 480);
  const std::vector<cv::Mat> lap = CirclePath(world, 40, 90);
  Pipeline visual(AerialPreset()), replayed(AerialPreset()), still(AerialPreset());
  for (int i = 0; i < 30; ++i) {
    const FrameResult v = visual.Process(Input(lap[i], 0));
    EXPECT_FALSE(v.external_odometry);
    // Given exactly what VO measured, the rest of the stack is unchanged.
    FrameInput given = Input(lap[i], 0, v.vo);
    given.measure_visual_odometry = true;
    const FrameResult r = replayed.Process(given);
    EXPECT_TRUE(r.external_odometry);
    FrameResult r_as_visual = r;
    r_as_visual.external_odometry = false;
    ExpectSameResult(r_as_visual, v);
    // Given zero motion, VO is still measured and reported when asked, but drives nothing.
    FrameInput zero = Input(lap[i], 0, Odometry{0, 0});
    zero.measure_visual_odometry = true;
    const FrameResult s = still.Process(zero);
    EXPECT_TRUE(Same(s.vo.rotation_rad, v.vo.rotation_rad));
    EXPECT_EQ(s.odometry.translation_m, 0.0);
    EXPECT_EQ(s.odometry.rotation_rad, 0.0);
  }
  double x, y, th;
  still.experience_map().CurrentPose(&x, &y, &th);
  EXPECT_EQ(x, 0.0);
  EXPECT_EQ(y, 0.0);
  EXPECT_EQ(th, 0.0);
  visual.experience_map().CurrentPose(&x, &y, &th);
  EXPECT_GT(std::abs(th), 0.05) << "the circle path turns, VO must see it";
}

TEST(Pipeline, GivenOdometrySkipsVisualOdometryAndChangesNothingElse) {
  // The same frames with and without measure_visual_odometry: only vo and vo_valid of the frames
  // with odometry differ, and the saved state (which holds VO's previous frame) is the same.
  Pipeline measured(AerialPreset()), skipped(AerialPreset());
  int with_odometry = 0;
  for (const FrameInput& frame : MixedSequence()) {
    FrameInput in = frame;
    in.measure_visual_odometry = true;
    const FrameResult a = measured.Process(in);
    in.measure_visual_odometry = false;
    FrameResult b = skipped.Process(in);
    if (in.odometry) {
      ++with_odometry;
      EXPECT_FALSE(b.vo_valid);
      EXPECT_EQ(b.vo.translation_m, 0.0);
      EXPECT_EQ(b.vo.rotation_rad, 0.0);
      b.vo_valid = a.vo_valid;
      b.vo = a.vo;
    }
    ExpectSameResult(b, a);
  }
  EXPECT_GT(with_odometry, 0);
  EXPECT_EQ(SaveBytes(skipped), SaveBytes(measured));
}

TEST(Pipeline, ExternalOdometryDrivesTheMapOnAStaticView) {
  const cv::Mat view = WorldTexture(10, 240, 200);
  Pipeline p(AerialPreset());
  FrameResult r;
  for (int i = 0; i < 6; ++i) {
    r = p.Process(Input(view, i, Odometry{1.0, 0.0}));
    EXPECT_TRUE(Same(r.odometry.translation_m, 1.0));
    EXPECT_TRUE(r.external_odometry);
    EXPECT_EQ(r.view.id, 0);
  }
  // Straight along +x, 1 m per frame from the start (the first frame's motion included).
  EXPECT_NEAR(r.map_x_m, 6.0, 1e-9);
  EXPECT_NEAR(r.map_y_m, 0.0, 1e-9);
  EXPECT_NEAR(r.map_th_rad, 0.0, 1e-12);
  // The pose cell packet moved 6 cells along its layer's heading (layer 18 = 180 deg).
  const double dx = std::fmod(r.pose_cells.x - 10 + 21 + 6, 21.0);
  EXPECT_NEAR(dx, 0.0, 0.15);
}

TEST(Pipeline, ExternalOdometryStillDrivesOnCorruptedFrames) {
  const cv::Mat view = WorldTexture(11, 240, 200);
  Pipeline p(AerialPreset());
  p.Process(Input(view, 0, Odometry{0, 0}));
  const FrameResult r = p.Process(Input(cv::Mat(200, 240, CV_8U, cv::Scalar(0)), 0, Odometry{2.0, 0.0}));
  EXPECT_TRUE(r.corrupted);
  EXPECT_NEAR(r.map_x_m, 2.0, 1e-12);
}

TEST(Pipeline, BadInputThrowsInvalidArgument) {
  Pipeline p(AerialPreset());
  const cv::Mat good = WorldTexture(12, 240, 200);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THROW(p.Process(Input(cv::Mat(), 0)), std::invalid_argument);
  EXPECT_THROW(p.Process(Input(good, 0, Odometry{nan, 0})), std::invalid_argument);
  EXPECT_THROW(p.Process(Input(good, 0, Odometry{0, nan})), std::invalid_argument);
  EXPECT_THROW(p.Process(Input(good, 0, Odometry{inf, 0})), std::invalid_argument);
  EXPECT_THROW(p.Process(Input(cv::Mat(200, 240, CV_16U, cv::Scalar(1000)), 0)), std::invalid_argument);
  EXPECT_THROW(p.Process(Input(cv::Mat(200, 240, CV_8UC2, cv::Scalar(1, 2)), 0)), std::invalid_argument);
  // Rejected input changes nothing.
  EXPECT_EQ(p.frames(), 0);
  EXPECT_EQ(p.templates().size(), 0);
  const FrameResult r = p.Process(Input(good, 0));
  EXPECT_EQ(r.frame, 0);
  EXPECT_TRUE(r.view.learnt);
  EXPECT_THROW(Pipeline{[] {
                 PipelineParams bad = AerialPreset();
                 bad.templates.subframe_px = 40;
                 return bad;
               }()},
               std::invalid_argument);
}

TEST(Pipeline, TimestampsAreCarriedNotUsed) {
  const std::vector<FrameInput> inputs = MixedSequence();
  Pipeline a(AerialPreset()), b(AerialPreset());
  for (const FrameInput& in : inputs) {
    FrameInput late = in;
    late.timestamp_s = in.timestamp_s * 3 + 100;
    const FrameResult ra = a.Process(in);
    FrameResult rb = b.Process(late);
    EXPECT_EQ(rb.timestamp_s, late.timestamp_s);
    rb.timestamp_s = ra.timestamp_s;
    ExpectSameResult(ra, rb);
  }
}

// Each stage's CPU time is measured on the calling thread: never negative, and over a lap and a
// half the stages that do work (matching, odometry, pose cells) take some. No claim on speed.
TEST(Pipeline, StageCpuTimesAreNonNegativeAndCounted) {
  Pipeline p(AerialPreset()), untimed(AerialPreset());
  FrameResult::StageCpuMs total;
  for (FrameInput in : MixedSequence()) {
    const FrameResult quiet = untimed.Process(in);
    for (double ms : {quiet.cpu_ms.view_prepare, quiet.cpu_ms.view_match, quiet.cpu_ms.odometry,
                      quiet.cpu_ms.pose_cells, quiet.cpu_ms.map}) {
      EXPECT_EQ(ms, 0) << "not asked for, frame " << quiet.frame;
    }
    in.measure_stage_cpu = true;
    const FrameResult r = p.Process(in);
    for (double ms : {r.cpu_ms.view_prepare, r.cpu_ms.view_match, r.cpu_ms.odometry, r.cpu_ms.pose_cells,
                      r.cpu_ms.map}) {
      EXPECT_GE(ms, 0) << "frame " << r.frame;
    }
    total.view_prepare += r.cpu_ms.view_prepare;
    total.view_match += r.cpu_ms.view_match;
    total.odometry += r.cpu_ms.odometry;
    total.pose_cells += r.cpu_ms.pose_cells;
  }
  EXPECT_GT(total.view_prepare, 0);
  EXPECT_GT(total.view_match, 0);
  EXPECT_GT(total.odometry, 0);
  EXPECT_GT(total.pose_cells, 0);
}

}  // namespace
}  // namespace ratslam
