#include "ratslam/view_templates.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>
#include <vector>

#include "ratslam/image.h"
#include "ratslam/sad.h"

namespace ratslam {
namespace {

// Smooth random texture: seeded uniform noise, Gaussian blurred, stretched to the full range.
cv::Mat Texture(unsigned seed, int width, int height, double sigma) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> byte(0, 255);
  cv::Mat noise(height, width, CV_32F);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) noise.at<float>(y, x) = static_cast<float>(byte(rng));
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT);
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  cv::Mat out;
  noise.convertTo(out, CV_8U);
  return out;
}

cv::Mat Noise(unsigned seed, int width, int height) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> byte(0, 255);
  cv::Mat out(height, width, CV_8U);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) out.at<uint8_t>(y, x) = static_cast<uint8_t>(byte(rng));
  return out;
}

// Template-scale parameters: Prepare's blur is a no-op and 32x32 input goes in unchanged, so the
// tests control the template images pixel by pixel.
ViewTemplateParams TemplateScale() {
  ViewTemplateParams p;
  p.blur_radius_px = 0;
  return p;
}

// The 32x32 window of a 48x48 texture at (8 - dx, 8 - dy): its content is the (8, 8) window's
// shifted by (+dx, +dy), i.e. frame(x, y) = reference(x - dx, y - dy).
cv::Mat Window(const cv::Mat& big, int dx, int dy) {
  return big(cv::Rect(8 - dx, 8 - dy, 32, 32)).clone();
}

TEST(ViewTemplates, PrepareNormalisesAndLaysOutShiftedBlocks) {
  const ViewTemplateParams p;  // aerial: s = 24, sigma = 4
  const ViewTemplates vt(p);
  const PreparedFrame f = vt.Prepare(Texture(3, 240, 200, 12) / 2);  // dim image, mean ~64
  ASSERT_EQ(f.image.rows, 32);
  ASSERT_EQ(f.image.cols, 32);
  EXPECT_NEAR(cv::mean(f.image)[0], 127.5, 1.0);
  EXPECT_EQ(f.shifted.size(), size_t(9 * 9) * PaddedBlockBytes(24 * 24));
  EXPECT_GT(f.contrast, p.min_contrast);
  // Block (dy, dx) = (-4, -4) is the first, and holds the window with corner (c - 4, c - 4).
  const int c = (32 - 24) / 2;
  EXPECT_EQ(f.shifted[0], f.image.at<uint8_t>(c - 4, c - 4));
  EXPECT_EQ(f.shifted[24 * 24 - 1], f.image.at<uint8_t>(c - 4 + 23, c - 4 + 23));
  // The last block is the (+4, +4) shift.
  const size_t last = size_t(80) * PaddedBlockBytes(24 * 24);
  EXPECT_EQ(f.shifted[last + 5 * 24 + 7], f.image.at<uint8_t>(c + 4 + 5, c + 4 + 7));
  EXPECT_EQ(vt.Prepare(cv::Mat(200, 240, CV_8U, cv::Scalar(90))).contrast, 0.0);
}

TEST(ViewTemplates, PrepareGivesOpenCvsTemplateAtBothPresets) {
  // Prepare blurs and reduces with GaussianBlurReflect and ResizeArea; the template must be the
  // bytes of cv::GaussianBlur + cv::resize (what the stored maps and results were made with).
  for (const PipelineParams& preset : {AerialPreset(), RoadPreset()}) {
    const ViewTemplates vt(preset.templates);
    const int w = preset.odometry.image_width_px, h = preset.odometry.image_height_px;
    for (unsigned seed = 0; seed < 8; ++seed) {
      const cv::Mat frame = seed % 2 ? Texture(seed, w, h, 6) : Noise(seed, w, h);
      const int k = 2 * static_cast<int>(std::lround(preset.templates.blur_radius_px)) + 1;
      cv::Mat blurred, small;
      cv::GaussianBlur(frame, blurred, cv::Size(k, k), 0, 0, cv::BORDER_REFLECT);
      const int size = preset.templates.template_size_px;
      cv::resize(blurred, small, cv::Size(size, size), 0, 0, cv::INTER_AREA);
      const PreparedFrame f = vt.Prepare(frame);
      EXPECT_EQ(cv::countNonZero(f.image != NormaliseMean(small)), 0) << preset.preset << " " << seed;
      EXPECT_EQ(f.contrast, Contrast(small)) << preset.preset << " " << seed;
    }
  }
}

TEST(ViewTemplates, IdenticalImageMatchesWithZeroScore) {
  ViewTemplates vt(TemplateScale());
  const cv::Mat img = Texture(1, 32, 32, 2);
  const TemplateMatch first = vt.Process(vt.Prepare(img), 7);
  EXPECT_TRUE(first.learnt);
  EXPECT_EQ(first.id, 0);
  EXPECT_TRUE(std::isnan(first.score));  // nothing to compare with
  EXPECT_TRUE(std::isnan(first.frame_difference));
  EXPECT_EQ(vt.learnt_frame(0), 7);
  const TemplateMatch again = vt.Process(vt.Prepare(img), 8);
  EXPECT_FALSE(again.learnt);
  EXPECT_FALSE(again.corrupted);
  EXPECT_EQ(again.id, 0);
  EXPECT_EQ(again.best_id, 0);
  EXPECT_EQ(again.score, 0.0);
  EXPECT_EQ(again.threshold, vt.params().default_threshold);
  EXPECT_EQ(again.shift_x_px, 0);
  EXPECT_EQ(again.shift_y_px, 0);
  EXPECT_EQ(again.frame_difference, 0.0);
  EXPECT_EQ(vt.size(), 1);
  // The stored image is the normalised frame.
  cv::Mat diff;
  cv::absdiff(vt.image(0), vt.Prepare(img).image, diff);
  EXPECT_EQ(cv::countNonZero(diff), 0);
}

TEST(ViewTemplates, ShiftedImageMatchesWithContentDisplacement) {
  const cv::Mat big = Texture(11, 48, 48, 2);
  const int shifts[][2] = {{2, -1}, {-3, 4}, {4, -4}, {0, 3}, {-1, 0}};
  for (const auto& s : shifts) {
    ViewTemplates vt(TemplateScale());
    ASSERT_TRUE(vt.Process(vt.Prepare(Window(big, 0, 0)), 0).learnt);
    const PreparedFrame frame = vt.Prepare(Window(big, s[0], s[1]));
    const TemplateMatch m = vt.Process(frame, 1);
    EXPECT_FALSE(m.learnt) << "shift " << s[0] << ", " << s[1];
    EXPECT_EQ(m.id, 0);
    EXPECT_EQ(m.shift_x_px, s[0]) << "shift " << s[0] << ", " << s[1];
    EXPECT_EQ(m.shift_y_px, s[1]) << "shift " << s[0] << ", " << s[1];
    // Only the mean normalisation of the two windows differs.
    EXPECT_LT(m.score, 0.02);
    int dx = 99, dy = 99;
    EXPECT_EQ(vt.Difference(frame, 0, &dx, &dy), m.score);
    EXPECT_EQ(dx, s[0]);
    EXPECT_EQ(dy, s[1]);
  }
}

TEST(ViewTemplates, ShiftBeyondOffsetRangeIsNotRecalled) {
  const cv::Mat big = Texture(12, 48, 48, 1.5);
  ViewTemplateParams p = TemplateScale();
  p.corrupted_gate = false;
  ViewTemplates vt(p);
  vt.Process(vt.Prepare(Window(big, 0, 0)), 0);
  const PreparedFrame inside = vt.Prepare(Window(big, 4, 0));
  const PreparedFrame outside = vt.Prepare(Window(big, 8, 0));
  EXPECT_LT(vt.Difference(inside, 0), 0.02);
  EXPECT_GT(vt.Difference(outside, 0), 2 * vt.Difference(inside, 0) + p.default_threshold);
  EXPECT_TRUE(vt.Process(outside, 1).learnt);
}

TEST(ViewTemplates, NovelImageLearns) {
  ViewTemplateParams p = TemplateScale();
  p.corrupted_gate = false;
  ViewTemplates vt(p);
  vt.Process(vt.Prepare(Texture(21, 32, 32, 2)), 0);
  const TemplateMatch m = vt.Process(vt.Prepare(Texture(22, 32, 32, 2)), 5);
  EXPECT_TRUE(m.learnt);
  EXPECT_EQ(m.id, 1);
  EXPECT_EQ(m.best_id, 0);  // the nearest one, even though it was not recalled
  EXPECT_GE(m.score / m.threshold, 1.0);
  EXPECT_EQ(vt.size(), 2);
  EXPECT_EQ(vt.learnt_frame(1), 5);
  EXPECT_EQ(vt.threshold(1), p.default_threshold);
}

TEST(ViewTemplates, RecallPicksSmallestScoreOverThreshold) {
  ViewTemplateParams p = TemplateScale();
  p.corrupted_gate = false;
  p.expectation = false;
  ViewTemplates vt(p);
  std::vector<cv::Mat> images;
  for (unsigned s = 0; s < 6; ++s) images.push_back(Texture(40 + s, 32, 32, 2));
  for (size_t i = 0; i < images.size(); ++i) ASSERT_TRUE(vt.Process(vt.Prepare(images[i]), 0).learnt);
  // Each image, slightly disturbed, recalls its own template.
  std::mt19937 rng(5);
  std::normal_distribution<double> jitter(0, 3);
  for (size_t i = 0; i < images.size(); ++i) {
    cv::Mat noisy = images[i].clone();
    for (int k = 0; k < noisy.rows * noisy.cols; ++k) {
      noisy.data[k] = cv::saturate_cast<uint8_t>(noisy.data[k] + jitter(rng));
    }
    const TemplateMatch m = vt.Process(vt.Prepare(noisy), 1);
    EXPECT_FALSE(m.learnt);
    EXPECT_EQ(m.id, int(i));
    EXPECT_GT(m.score, 0.0);
    EXPECT_LT(m.score, p.default_threshold);
  }
}

// Learns n distinct template-scale images (gate off, so unrelated frames are not rejected).
std::vector<cv::Mat> LearnDistinct(ViewTemplates* vt, int n) {
  std::vector<cv::Mat> images;
  for (int i = 0; i < n; ++i) {
    images.push_back(Texture(100 + i, 32, 32, 2));
    const TemplateMatch m = vt->Process(vt->Prepare(images.back()), i);
    EXPECT_TRUE(m.learnt) << i;
    EXPECT_EQ(m.id, i);
  }
  return images;
}

// eq. 8 for one template, computed independently of the library.
double Eq8(double t, bool primed, const ViewTemplateParams& p) {
  const double td = p.default_threshold;
  const double psi = p.expectation_increment * (p.expectation_increment_relative ? td : 1.0);
  t += (primed ? psi : 0.0) - p.threshold_decay * (t - td);
  return std::min(std::max(t, td), p.max_threshold_factor * td);
}

void CheckExpectation(ViewTemplateParams p) {
  p.blur_radius_px = 0;
  p.corrupted_gate = false;
  ViewTemplates vt(p);
  const int n = 12, mu = p.expectation_range;
  const std::vector<cv::Mat> images = LearnDistinct(&vt, n);
  const double td = p.default_threshold;
  for (int i = 0; i < n; ++i) ASSERT_EQ(vt.threshold(i), td) << "learning primes nothing";

  const int recalled = 3;
  ASSERT_EQ(vt.Process(vt.Prepare(images[recalled]), n).id, recalled);
  const double primed_once = Eq8(td, true, p);
  ASSERT_GT(primed_once, td);
  for (int i = 0; i < n; ++i) {
    const bool primed = i > recalled && i <= recalled + mu;
    EXPECT_DOUBLE_EQ(vt.threshold(i), primed ? primed_once : td) << "template " << i;
  }
  // Recalling it again primes the same ones once more.
  ASSERT_EQ(vt.Process(vt.Prepare(images[recalled]), n + 1).id, recalled);
  const double primed_twice = Eq8(primed_once, true, p);
  for (int i = 0; i < n; ++i) {
    const bool primed = i > recalled && i <= recalled + mu;
    EXPECT_DOUBLE_EQ(vt.threshold(i), primed ? primed_twice : td) << "template " << i;
  }
  // Recalling the newest template primes nothing that exists: the primed ones decay at alpha.
  double expected = primed_twice;
  for (int frame = 0; frame < 4; ++frame) {
    ASSERT_EQ(vt.Process(vt.Prepare(images[n - 1]), n + 2 + frame).id, n - 1);
    expected = Eq8(expected, false, p);
  }
  EXPECT_NEAR(expected - td, (primed_twice - td) * std::pow(1 - p.threshold_decay, 4), 1e-12);
  for (int i = 0; i < n; ++i) {
    const bool primed = i > recalled && i <= recalled + mu;
    EXPECT_NEAR(vt.threshold(i), primed ? expected : td, 1e-12) << "template " << i;
  }
  EXPECT_LT(expected, primed_twice);
  EXPECT_GT(expected, td);
}

TEST(ViewTemplates, ExpectationOverThousandsOfFramesIsEq8ForEveryTemplate) {
  // Process updates only the thresholds that can change; the result must be eq. 8 applied to
  // every template on every frame, bit for bit: through random recalls, a decay long enough to
  // come to rest (a few ulps above T_D, where the decay rounds away), renewed priming, and a
  // Save/Load in the middle (the loaded store cannot know which thresholds rest).
  ViewTemplateParams p;
  p.blur_radius_px = 0;
  p.corrupted_gate = false;
  p.expectation_increment_relative = true;
  ViewTemplates vt(p);
  const int n = 40;
  const std::vector<cv::Mat> images = LearnDistinct(&vt, n);
  std::vector<double> ref(n, p.default_threshold);
  std::mt19937 rng(21);
  auto recall = [&](ViewTemplates& store, int id, int64_t frame) {
    const TemplateMatch m = store.Process(store.Prepare(images[id]), frame);
    ASSERT_EQ(m.id, id);
    for (int i = 0; i < n; ++i) ref[i] = Eq8(ref[i], i > id && i <= id + p.expectation_range, p);
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(std::memcmp(&ref[i], &store.thresholds()[i], sizeof(double)), 0)
          << "template " << i << " at frame " << frame << ": " << store.thresholds()[i] << " vs " << ref[i];
    }
  };
  int64_t frame = n;
  for (int k = 0; k < 300; ++k) recall(vt, static_cast<int>(rng() % n), frame++);
  for (int k = 0; k < 2500; ++k) recall(vt, n - 1, frame++);  // primes nothing: all decay
  int resting_above_td = 0;
  for (double t : vt.thresholds()) resting_above_td += t != p.default_threshold;
  for (int k = 0; k < 300; ++k) recall(vt, static_cast<int>(rng() % n), frame++);
  std::stringstream buffer;
  BinaryWriter w(buffer);
  vt.Save(w);
  ViewTemplates loaded(p);
  BinaryReader r(buffer);
  loaded.Load(r);
  for (int k = 0; k < 300; ++k) recall(loaded, k % 3 == 0 ? n - 1 : static_cast<int>(rng() % n), frame++);
  // The decay must have reached a resting value somewhere above T_D for the test to mean much.
  EXPECT_GT(resting_above_td, 0);
}

TEST(ViewTemplates, ExpectationPrimesTheMuSuccessorsAndDecays) {
  ViewTemplateParams p;
  p.expectation_increment = 0.01;  // absolute, small enough not to clamp at T_M = 0.12
  CheckExpectation(p);
}

TEST(ViewTemplates, ExpectationWithRelativeIncrement) {
  ViewTemplateParams p;
  p.expectation_increment_relative = true;  // psi * T_D = 0.006 per frame
  CheckExpectation(p);
}

TEST(ViewTemplates, ExpectationWithDefaultIncrementClampsAtMax) {
  ViewTemplateParams p;  // psi = 0.1 > T_M - T_D = 0.06: one recall lifts T to T_M
  ASSERT_EQ(Eq8(p.default_threshold, true, p), p.max_threshold_factor * p.default_threshold);
  CheckExpectation(p);
}

TEST(ViewTemplates, ExpectationRangeOfTheRoadPreset) {
  ViewTemplateParams p;
  p.expectation_range = 7;
  p.expectation_increment = 0.02;
  CheckExpectation(p);
}

TEST(ViewTemplates, ExpectationNearTheNewestTemplate) {
  ViewTemplateParams p = TemplateScale();
  p.corrupted_gate = false;
  ViewTemplates vt(p);
  const std::vector<cv::Mat> images = LearnDistinct(&vt, 8);
  ASSERT_EQ(vt.Process(vt.Prepare(images[5]), 8).id, 5);  // primes 6, 7 (8..10 do not exist)
  const double tm = p.max_threshold_factor * p.default_threshold;
  for (int i = 0; i < 8; ++i) EXPECT_EQ(vt.threshold(i), i > 5 ? tm : p.default_threshold) << i;
}

TEST(ViewTemplates, ThresholdsStayWithinBoundsOverManyFrames) {
  for (bool relative : {false, true}) {
    ViewTemplateParams p = TemplateScale();
    p.corrupted_gate = false;
    p.expectation_increment_relative = relative;
    ViewTemplates vt(p);
    std::vector<cv::Mat> scenes;
    for (unsigned s = 0; s < 15; ++s) scenes.push_back(Texture(200 + s, 32, 32, 2));
    std::mt19937 rng(77);
    std::uniform_int_distribution<int> pick(0, 14), step(-1, 2);
    std::normal_distribution<double> jitter(0, 4);
    const double td = p.default_threshold, tm = p.max_threshold_factor * td;
    int scene = 0, recalls = 0, above = 0;
    for (int frame = 0; frame < 300; ++frame) {
      // Mostly a route through the scenes in order, sometimes a jump.
      scene = frame % 37 == 0 ? pick(rng) : (scene + step(rng) + 15) % 15;
      cv::Mat img = scenes[scene].clone();
      for (int k = 0; k < img.rows * img.cols; ++k) {
        img.data[k] = cv::saturate_cast<uint8_t>(img.data[k] + jitter(rng));
      }
      const TemplateMatch m = vt.Process(vt.Prepare(img), frame);
      if (!m.learnt) ++recalls;
      for (int i = 0; i < vt.size(); ++i) {
        ASSERT_GE(vt.threshold(i), td) << "frame " << frame << " template " << i;
        ASSERT_LE(vt.threshold(i), tm) << "frame " << frame << " template " << i;
        if (vt.threshold(i) > td) ++above;
      }
    }
    EXPECT_GT(recalls, 150) << "the test must exercise recall";
    EXPECT_GT(above, 0) << "the test must exercise expectation";
  }
}

TEST(ViewTemplates, WithoutExpectationThresholdsStayDefault) {
  ViewTemplateParams p = TemplateScale();
  p.corrupted_gate = false;
  p.expectation = false;
  ViewTemplates vt(p);
  const std::vector<cv::Mat> images = LearnDistinct(&vt, 10);
  for (int frame = 0; frame < 60; ++frame) {
    const TemplateMatch m = vt.Process(vt.Prepare(images[frame % 10]), 10 + frame);
    ASSERT_EQ(m.id, frame % 10);
    for (int i = 0; i < vt.size(); ++i) ASSERT_EQ(vt.threshold(i), p.default_threshold);
  }
}

void ExpectRejected(const TemplateMatch& m, int templates_before, const ViewTemplates& vt,
                    const char* what) {
  EXPECT_TRUE(m.corrupted) << what;
  EXPECT_FALSE(m.learnt) << what;
  EXPECT_EQ(m.id, -1) << what;
  EXPECT_EQ(vt.size(), templates_before) << what << " must learn nothing";
}

TEST(ViewTemplates, GateRejectsBlackWhiteAndNoiseAtTemplateScale) {
  ViewTemplates vt(TemplateScale());
  const cv::Mat big = Texture(31, 48, 48, 2);
  ASSERT_TRUE(vt.Process(vt.Prepare(Window(big, 0, 0)), 0).learnt);
  ASSERT_FALSE(vt.Process(vt.Prepare(Window(big, 1, 0)), 1).corrupted);
  const int n = vt.size();
  ExpectRejected(vt.Process(vt.Prepare(cv::Mat(32, 32, CV_8U, cv::Scalar(0))), 2), n, vt, "black");
  ExpectRejected(vt.Process(vt.Prepare(cv::Mat(32, 32, CV_8U, cv::Scalar(255))), 3), n, vt, "white");
  const TemplateMatch noise = vt.Process(vt.Prepare(Noise(9, 32, 32)), 4);
  ExpectRejected(noise, n, vt, "noise");
  EXPECT_GT(noise.frame_difference, vt.params().corrupt_threshold);
  // The good frame after the noise differs from it a lot, but not from the last good frame.
  const TemplateMatch next = vt.Process(vt.Prepare(Window(big, 2, 0)), 5);
  EXPECT_GT(next.frame_difference, vt.params().corrupt_threshold);
  EXPECT_FALSE(next.corrupted);
  EXPECT_EQ(next.id, 0);
}

TEST(ViewTemplates, GateRejectsBlackWhiteAndNoiseAtOdometryResolution) {
  const ViewTemplateParams p;  // default blur, frames of 240 x 200
  ViewTemplates vt(p);
  const cv::Mat scene = Texture(32, 260, 200, 10);
  auto good = [&](int x) { return scene(cv::Rect(x, 0, 240, 200)).clone(); };
  ASSERT_TRUE(vt.Process(vt.Prepare(good(0)), 0).learnt);
  const int n = vt.size();
  ExpectRejected(vt.Process(vt.Prepare(cv::Mat(200, 240, CV_8U, cv::Scalar(0))), 1), n, vt, "black");
  ExpectRejected(vt.Process(vt.Prepare(cv::Mat(200, 240, CV_8U, cv::Scalar(255))), 2), n, vt, "white");
  ExpectRejected(vt.Process(vt.Prepare(Noise(3, 240, 200)), 3), n, vt, "noise");
  ExpectRejected(vt.Process(vt.Prepare(Noise(4, 240, 200)), 4), n, vt, "second noise");
  // A single noise frame between two good frames.
  EXPECT_FALSE(vt.Process(vt.Prepare(good(4)), 5).corrupted);
  ExpectRejected(vt.Process(vt.Prepare(Noise(5, 240, 200)), 6), vt.size(), vt, "noise between");
  const TemplateMatch after = vt.Process(vt.Prepare(good(8)), 7);
  EXPECT_FALSE(after.corrupted);
  EXPECT_FALSE(after.learnt);
  EXPECT_EQ(after.id, 0);
}

TEST(ViewTemplates, GateRejectsPixelNoiseOfAnyAmplitude) {
  // Pixel noise blurs away to a nearly flat frame whose D to a scene is that of an ordinary
  // other place, so neither contrast nor frame difference alone reveals it; the share of its
  // contrast that survives the blur does.
  const ViewTemplateParams p;
  ViewTemplates vt(p);
  const cv::Mat scene = Texture(33, 240, 200, 10);
  ASSERT_TRUE(vt.Process(vt.Prepare(scene), 0).learnt);
  std::mt19937 rng(8);
  std::uniform_int_distribution<int> coin(0, 1);
  std::normal_distribution<double> gauss(128, 40);
  cv::Mat salt(200, 240, CV_8U), gaussian(200, 240, CV_8U);
  for (int i = 0; i < 240 * 200; ++i) {
    salt.data[i] = coin(rng) ? 255 : 0;
    gaussian.data[i] = cv::saturate_cast<uint8_t>(gauss(rng));
  }
  const PreparedFrame salt_frame = vt.Prepare(salt);
  EXPECT_GT(salt_frame.contrast, 2 * p.min_contrast);  // contrast alone would let it through
  EXPECT_LT(salt_frame.structure, p.min_structure);
  ExpectRejected(vt.Process(salt_frame, 1), 1, vt, "salt and pepper");
  ExpectRejected(vt.Process(vt.Prepare(gaussian), 2), 1, vt, "gaussian noise");
  // A scene with fine detail and moderate sensor noise is still a scene.
  cv::Mat noisy = Texture(34, 240, 200, 2);
  for (int i = 0; i < 240 * 200; ++i) {
    noisy.data[i] = cv::saturate_cast<uint8_t>(noisy.data[i] + 0.5 * (gauss(rng) - 128));
  }
  const PreparedFrame fine = vt.Prepare(noisy);
  EXPECT_GT(fine.structure, p.min_structure);
  EXPECT_FALSE(vt.Process(fine, 3).corrupted);
}

TEST(ViewTemplates, GateOffAcceptsEverything) {
  ViewTemplateParams p = TemplateScale();
  p.corrupted_gate = false;
  ViewTemplates vt(p);
  vt.Process(vt.Prepare(Texture(1, 32, 32, 2)), 0);
  const TemplateMatch m = vt.Process(vt.Prepare(cv::Mat(32, 32, CV_8U, cv::Scalar(0))), 1);
  EXPECT_FALSE(m.corrupted);
  EXPECT_GE(m.id, 0);
  EXPECT_FALSE(std::isnan(m.frame_difference));  // still measured
}

TEST(ViewTemplates, CorruptedFirstFrameThenHighContrastFrame) {
  // Nothing accepted yet: the frame after a rejected first frame has no good frame to be compared
  // with, and must be judged on its own (it used to read an empty reference).
  const ViewTemplateParams p;
  ViewTemplates vt(p);
  cv::Mat checker(200, 240, CV_8U);
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 240; ++x) checker.at<uint8_t>(y, x) = ((x / 40 + y / 40) % 2) ? 255 : 0;
  ExpectRejected(vt.Process(vt.Prepare(cv::Mat(200, 240, CV_8U, cv::Scalar(0))), 0), 0, vt, "black");
  const TemplateMatch m = vt.Process(vt.Prepare(checker), 1);
  ASSERT_GT(m.frame_difference, p.corrupt_threshold);  // the case that needs the reference
  EXPECT_FALSE(m.corrupted);
  EXPECT_TRUE(m.learnt);
  EXPECT_EQ(vt.size(), 1);
}

TEST(ViewTemplates, CorruptedFramesDecayThresholds) {
  ViewTemplateParams p = TemplateScale();
  p.expectation_increment = 0.01;
  p.corrupted_gate = false;
  ViewTemplates vt(p);
  const std::vector<cv::Mat> images = LearnDistinct(&vt, 3);
  ASSERT_EQ(vt.Process(vt.Prepare(images[0]), 3).id, 0);
  const double primed = vt.threshold(1);
  ASSERT_GT(primed, p.default_threshold);
  ViewTemplateParams gated = p;
  gated.corrupted_gate = true;
  // Same state with the gate on: carry it over through Save/Load.
  std::stringstream buffer;
  BinaryWriter w(buffer);
  vt.Save(w);
  ViewTemplates vt2(gated);
  BinaryReader r(buffer);
  vt2.Load(r);
  ASSERT_TRUE(vt2.Process(vt2.Prepare(cv::Mat(32, 32, CV_8U, cv::Scalar(0))), 4).corrupted);
  EXPECT_DOUBLE_EQ(vt2.threshold(1), Eq8(primed, false, p));
}

TEST(ViewTemplates, LoadRejectsAThresholdThatIsNotAFiniteNonNegativeNumber) {
  ViewTemplateParams p;
  p.blur_radius_px = 0;
  p.corrupted_gate = false;
  ViewTemplates vt(p);
  LearnDistinct(&vt, 3);
  std::stringstream buffer;
  BinaryWriter w(buffer);
  vt.Save(w);
  const std::string saved = buffer.str();
  char td_bytes[sizeof(double)];
  std::memcpy(td_bytes, &p.default_threshold, sizeof td_bytes);
  const size_t at = saved.find(std::string(td_bytes, sizeof td_bytes));
  ASSERT_NE(at, std::string::npos);
  for (double bad : {std::nan(""), -0.5, std::numeric_limits<double>::infinity()}) {
    std::string corrupt = saved;
    std::memcpy(&corrupt[at], &bad, sizeof bad);
    std::stringstream in(corrupt);
    BinaryReader r(in);
    ViewTemplates loaded(p);
    EXPECT_THROW(loaded.Load(r), std::runtime_error) << bad;
  }
  std::stringstream good(saved);
  BinaryReader r(good);
  ViewTemplates loaded(p);
  EXPECT_NO_THROW(loaded.Load(r));
}

TEST(ViewTemplates, SaveLoadContinuesIdentically) {
  ViewTemplateParams p;
  const cv::Mat scene = Texture(50, 400, 200, 10);
  auto frame = [&](int i) { return scene(cv::Rect((i * 7) % 160, 0, 240, 200)).clone(); };
  ViewTemplates a(p);
  for (int i = 0; i < 25; ++i) a.Process(a.Prepare(frame(i)), i);
  std::stringstream buffer;
  BinaryWriter w(buffer);
  a.Save(w);
  ViewTemplates b(p);
  BinaryReader r(buffer);
  b.Load(r);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 1);
  for (int i = 25; i < 60; ++i) {
    const cv::Mat f = frame(i);
    const TemplateMatch ma = a.Process(a.Prepare(f), i), mb = b.Process(b.Prepare(f), i);
    ASSERT_EQ(ma.id, mb.id) << i;
    ASSERT_EQ(ma.learnt, mb.learnt);
    ASSERT_EQ(ma.shift_x_px, mb.shift_x_px);
    ASSERT_EQ(ma.frame_difference, mb.frame_difference);
    if (!std::isnan(ma.score)) {
      ASSERT_EQ(ma.score, mb.score);
    }
    ASSERT_EQ(a.thresholds(), b.thresholds());
  }
  // Another template size cannot load this state.
  ViewTemplateParams other = p;
  other.subframe_px = 20;
  ViewTemplates c(other);
  std::stringstream again(buffer.str());
  BinaryReader r2(again);
  EXPECT_THROW(c.Load(r2), std::runtime_error);
}

}  // namespace
}  // namespace ratslam
