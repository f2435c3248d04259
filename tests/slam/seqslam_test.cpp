#include "ratslam/seqslam.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace ratslam {
namespace {

// Place p's view: smooth seeded random texture (blurred uniform noise stretched to the full
// range), 128 x 64 so Process reduces it to 64 x 32. Distinct seeds give unrelated places.
cv::Mat Place(int p) {
  std::mt19937 rng(1000u + static_cast<unsigned>(p));
  std::uniform_int_distribution<int> byte(0, 255);
  cv::Mat noise(64, 128, CV_32F);
  for (int y = 0; y < noise.rows; ++y)
    for (int x = 0; x < noise.cols; ++x) noise.at<float>(y, x) = static_cast<float>(byte(rng));
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 3, 3, cv::BORDER_REFLECT);
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  cv::Mat out;
  noise.convertTo(out, CV_8U);
  return out;
}

// A revisit of a view: gain, offset and per-pixel Gaussian noise (seeded by the caller's rng).
cv::Mat Revisit(const cv::Mat& view, std::mt19937& rng, double gain = 0.7, double bias = 30,
                double noise_std = 10) {
  std::normal_distribution<double> noise(0, noise_std);
  cv::Mat out(view.size(), CV_8U);
  for (int i = 0; i < view.rows * view.cols; ++i) {
    out.data[i] = cv::saturate_cast<uint8_t>(gain * view.data[i] + bias + noise(rng));
  }
  return out;
}

// Places on the test route: a revisit's candidates (the frames before exclude_recent = 50) must
// hold the place, its +-10 neighbours and at least 21 competitors.
constexpr int kRoute = 120;

// Share of frames in [from, to) of a pass whose recall lies within +-1 of truth(i).
double RecallShare(const std::vector<SeqSlamMatch>& pass, int from, int to,
                   const std::function<int(int)>& truth) {
  int good = 0;
  for (int i = from; i < to; ++i) {
    good += pass[i].matched && std::abs(pass[i].place_id - truth(i)) <= 1 ? 1 : 0;
  }
  return static_cast<double>(good) / (to - from);
}

void ExpectRejected(const SeqSlamParams& p, const std::string& field) {
  try {
    SeqSlam s(p);
    ADD_FAILURE() << field << ": accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(SeqSlam, ValidationNamesTheField) {
  const SeqSlamParams ok;
  EXPECT_NO_THROW(SeqSlam{ok});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    std::string field;
    std::function<void(SeqSlamParams&)> set;
  };
  const std::vector<Case> cases = {
      {"image_width_px", [](SeqSlamParams& p) { p.image_width_px = 0; }},
      {"image_width_px", [](SeqSlamParams& p) { p.image_width_px = 100000; }},
      {"image_height_px", [](SeqSlamParams& p) { p.image_height_px = -3; }},
      {"patch_size_px", [](SeqSlamParams& p) { p.patch_size_px = 1; }},
      {"patch_size_px", [](SeqSlamParams& p) { p.patch_size_px = 33; }},  // > height 32
      {"sequence_length", [](SeqSlamParams& p) { p.sequence_length = 0; }},
      {"velocity_min", [](SeqSlamParams& p) { p.velocity_min = 0; }},
      {"velocity_min", [=](SeqSlamParams& p) { p.velocity_min = nan; }},
      {"velocity_max", [](SeqSlamParams& p) { p.velocity_max = 0.5; }},  // < velocity_min
      {"velocity_max", [=](SeqSlamParams& p) { p.velocity_max = inf; }},
      {"velocity_steps", [](SeqSlamParams& p) { p.velocity_steps = 0; }},
      {"contrast_window", [](SeqSlamParams& p) { p.contrast_window = 0; }},
      {"exclude_recent", [](SeqSlamParams& p) { p.exclude_recent = -1; }},
      {"uniqueness_threshold", [](SeqSlamParams& p) { p.uniqueness_threshold = 0; }},
      {"uniqueness_threshold", [](SeqSlamParams& p) { p.uniqueness_threshold = 1.5; }},
      {"uniqueness_threshold", [=](SeqSlamParams& p) { p.uniqueness_threshold = nan; }},
      {"uniqueness_window", [](SeqSlamParams& p) { p.uniqueness_window = -1; }},
  };
  for (const Case& c : cases) {
    SeqSlamParams p = ok;
    c.set(p);
    ExpectRejected(p, c.field);
  }
  // Limits are inclusive.
  SeqSlamParams edge;
  edge.velocity_max = edge.velocity_min;
  edge.velocity_steps = 1;
  edge.sequence_length = 1;
  edge.uniqueness_threshold = 1;
  edge.exclude_recent = 0;
  edge.uniqueness_window = 0;
  EXPECT_NO_THROW(SeqSlam{edge});
}

TEST(SeqSlam, RejectsEmptyAndUnsupportedImages) {
  SeqSlam s{SeqSlamParams{}};
  EXPECT_THROW(s.Process(cv::Mat()), std::invalid_argument);
  EXPECT_THROW(s.Process(cv::Mat(64, 128, CV_16U, cv::Scalar(0))), std::invalid_argument);
  EXPECT_THROW(s.Process(cv::Mat(64, 128, CV_8UC2, cv::Scalar(0, 0))), std::invalid_argument);
  // A rejected image is not a frame.
  EXPECT_EQ(s.templates(), 0);
}

TEST(SeqSlam, PatchNormaliseFlatImageIsZero) {
  const cv::Mat z = PatchNormalise(cv::Mat(32, 64, CV_8U, cv::Scalar(90)), 8);
  ASSERT_EQ(z.type(), CV_32F);
  ASSERT_EQ(z.size(), cv::Size(64, 32));
  EXPECT_EQ(cv::countNonZero(z), 0);
}

TEST(SeqSlam, PatchNormaliseGradientHasZeroMeanUnitStdPerPatch) {
  // 20 x 12 with P = 8: the last patch column is 4 wide and the last row 4 high.
  cv::Mat g(12, 20, CV_8U);
  for (int y = 0; y < g.rows; ++y)
    for (int x = 0; x < g.cols; ++x) g.at<uint8_t>(y, x) = static_cast<uint8_t>(5 * x + 3 * y);
  const cv::Mat z = PatchNormalise(g, 8);
  for (int y0 = 0; y0 < g.rows; y0 += 8) {
    for (int x0 = 0; x0 < g.cols; x0 += 8) {
      const cv::Rect r(x0, y0, std::min(8, g.cols - x0), std::min(8, g.rows - y0));
      cv::Scalar mean, std;
      cv::meanStdDev(z(r), mean, std);
      EXPECT_NEAR(mean[0], 0.0, 1e-6) << x0 << ", " << y0;
      EXPECT_NEAR(std[0], 1.0, 1e-5) << x0 << ", " << y0;
      // Normalisation keeps the order: the gradient still rises to the right.
      EXPECT_LT(z.at<float>(y0, x0), z.at<float>(y0, x0 + 1));
    }
  }
  // A gain and offset change nothing (up to rounding of the scaled image).
  cv::Mat brighter;
  g.convertTo(brighter, CV_8U, 1.0, 40);
  cv::Mat diff;
  cv::absdiff(PatchNormalise(brighter, 8), z, diff);
  EXPECT_LT(cv::norm(diff, cv::NORM_INF), 1e-5);
}

TEST(SeqSlam, SecondPassRecallsFirstPass) {
  const int n = kRoute;
  SeqSlam s{SeqSlamParams{}};
  const int ds = s.params().sequence_length;
  for (int p = 0; p < n; ++p) {
    const SeqSlamMatch m = s.Process(Place(p));
    EXPECT_EQ(m.frame, p);
    EXPECT_TRUE(m.new_place) << p;
    EXPECT_FALSE(m.matched) << p;
    EXPECT_EQ(m.place_id, p);  // every novel frame is a template; ids are template indices
    EXPECT_EQ(s.place(p), p);
  }
  EXPECT_EQ(s.templates(), n);
  std::mt19937 rng(7);
  std::vector<SeqSlamMatch> pass;
  for (int p = 0; p < n; ++p) pass.push_back(s.Process(Revisit(Place(p), rng)));
  // From the ds-th frame of the pass on, the whole sequence lies in the revisit.
  EXPECT_GE(RecallShare(pass, ds, n, [](int i) { return i; }), 0.95);
  for (int p = ds; p < n; ++p) {
    if (!pass[p].matched) continue;
    EXPECT_FALSE(pass[p].new_place);
    EXPECT_LT(pass[p].ratio, s.params().uniqueness_threshold);
    EXPECT_GE(pass[p].score, 0.0);
  }
  // Every frame is a template; a recalling one carries the place it recalled.
  EXPECT_EQ(s.templates(), 2 * n);
  for (int p = 0; p < n; ++p) EXPECT_EQ(s.place(n + p), pass[p].place_id);
  EXPECT_GE(s.MemoryBytes(), size_t(s.templates()) * 64 * 32);
}

class SeqSlamSpeed : public ::testing::TestWithParam<double> {};

TEST_P(SeqSlamSpeed, RevisitAtAnotherSpeedMatches) {
  const double speed = GetParam();  // places per frame on the second pass, inside [0.8, 1.25]
  const int n = kRoute;
  SeqSlam s{SeqSlamParams{}};
  for (int p = 0; p < n; ++p) ASSERT_FALSE(s.Process(Place(p)).matched);
  std::mt19937 rng(11);
  const auto truth = [speed](int i) { return static_cast<int>(std::floor(speed * i)); };
  std::vector<SeqSlamMatch> pass;
  for (int i = 0; truth(i) < n; ++i) pass.push_back(s.Process(Revisit(Place(truth(i)), rng)));
  const int ds = s.params().sequence_length;
  EXPECT_GE(RecallShare(pass, ds, static_cast<int>(pass.size()), truth), 0.9) << speed;
}

INSTANTIATE_TEST_SUITE_P(Speeds, SeqSlamSpeed, ::testing::Values(0.85, 1.2));

TEST(SeqSlam, NeverSeenImagesAreNotRecalled) {
  SeqSlam s{SeqSlamParams{}};
  const int n = kRoute;
  for (int p = 0; p < n; ++p) s.Process(Place(p));
  int scored = 0;
  for (int p = 0; p < 60; ++p) {
    const SeqSlamMatch m = s.Process(Place(5000 + p));
    EXPECT_FALSE(m.matched) << p;
    EXPECT_TRUE(m.new_place);
    EXPECT_EQ(m.place_id, n + p);
    if (!std::isnan(m.ratio)) {
      ++scored;
      EXPECT_GE(m.ratio, s.params().uniqueness_threshold);
      EXPECT_GE(m.best_id, 0);
    }
  }
  EXPECT_EQ(scored, 60);  // the uniqueness rule, not a missing score, rejected them
}

TEST(SeqSlam, SequenceResolvesAnAliasedFrame) {
  // Place 100 looks exactly like place 20: one frame cannot tell them apart, its sequence can.
  const auto view = [](int p) { return Place(p == 100 ? 20 : p); };
  SeqSlam s{SeqSlamParams{}};
  const int n = kRoute;
  for (int p = 0; p < n; ++p) {
    const SeqSlamMatch m = s.Process(view(p));
    EXPECT_FALSE(m.matched) << p;  // includes 100: one matching frame is no sequence
  }
  std::mt19937 rng(3);
  for (int p = 0; p < n; ++p) {
    const SeqSlamMatch m = s.Process(Revisit(view(p), rng));
    if (p == 20 || p == 100 || p == 101) {
      EXPECT_TRUE(m.matched) << p;
      EXPECT_NEAR(m.place_id, p, 1) << p;
    }
  }
  // Single frames (ds = 1) take place 100 for place 20 on the first pass already.
  SeqSlamParams single;
  single.sequence_length = 1;
  SeqSlam one(single);
  for (int p = 0; p < n; ++p) {
    const SeqSlamMatch m = one.Process(view(p));
    EXPECT_EQ(m.matched, p == 100) << p;
    if (p == 100) {
      EXPECT_EQ(m.place_id, 20);
    }
  }
}

// A continuous route: frame i is the 128 x 64 window at x = 4 i of one long seeded texture, so
// neighbouring frames overlap and unrelated stretches are now and then faintly alike.
TEST(SeqSlam, ContinuousRouteNeedsTheWideContrastWindow) {
  const int n = 300;
  std::mt19937 rng(77);
  std::uniform_int_distribution<int> byte(0, 255);
  cv::Mat noise(64, 4 * n + 128, CV_32F);
  for (int y = 0; y < noise.rows; ++y)
    for (int x = 0; x < noise.cols; ++x) noise.at<float>(y, x) = static_cast<float>(byte(rng));
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5, 1.5, cv::BORDER_REFLECT);
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  cv::Mat strip;
  noise.convertTo(strip, CV_8U);
  const auto view = [&](int i) { return strip(cv::Rect(4 * i, 0, 128, 64)).clone(); };

  SeqSlamParams paper;
  paper.contrast_window = 10;  // the paper's R_window
  SeqSlam s{SeqSlamParams{}}, narrow(paper);
  int false_recalls = 0, narrow_false_recalls = 0;
  for (int i = 0; i < n; ++i) {
    const cv::Mat v = view(i);
    false_recalls += s.Process(v).matched ? 1 : 0;
    narrow_false_recalls += narrow.Process(v).matched ? 1 : 0;
  }
  EXPECT_EQ(false_recalls, 0);
  // Capped at sqrt(20) = 4.5 local std, a true match is hardly better than chance likeness.
  EXPECT_GT(narrow_false_recalls, 5);
  std::vector<SeqSlamMatch> pass;
  for (int i = 0; i < n; ++i) pass.push_back(s.Process(Revisit(view(i), rng)));
  EXPECT_GE(RecallShare(pass, s.params().sequence_length, n, [](int i) { return i; }), 0.95);
}

TEST(SeqSlam, RecentFramesAreNeverCandidates) {
  // A robot standing still: the same view every frame. Its templates are all recent.
  SeqSlam s{SeqSlamParams{}};
  const cv::Mat v = Place(1);
  for (int i = 0; i < 40; ++i) {
    const SeqSlamMatch m = s.Process(v);
    EXPECT_FALSE(m.matched);
    EXPECT_TRUE(m.new_place);
    EXPECT_EQ(m.best_id, -1);
    EXPECT_TRUE(std::isnan(m.score));
    EXPECT_TRUE(std::isnan(m.ratio));
  }
  // With nothing excluded, the identical templates are all perfect and equally good: not unique.
  SeqSlamParams p;
  p.exclude_recent = 0;
  SeqSlam all(p);
  for (int i = 0; i < 40; ++i) EXPECT_FALSE(all.Process(v).matched) << i;
}

TEST(SeqSlam, FewerThanSequenceLengthFramesGiveNoScore) {
  SeqSlamParams p;
  p.exclude_recent = 0;
  SeqSlam s(p);
  for (int i = 0; i < p.sequence_length - 1; ++i) {
    const SeqSlamMatch m = s.Process(Place(i));
    EXPECT_TRUE(std::isnan(m.score)) << i;
    EXPECT_EQ(m.best_id, -1);
  }
}

// Three laps of one route. Lap 3 has two good sequences per place, through laps 1 and 2; lap
// 2's templates carry lap 1's place ids, so they do not compete and lap 3 recalls lap 1's ids.
TEST(SeqSlam, ThirdLapRecallsTheFirstLapsPlaces) {
  const int n = kRoute;
  SeqSlam s{SeqSlamParams{}};
  std::mt19937 rng(5);
  std::vector<std::vector<SeqSlamMatch>> laps(3);
  for (auto& lap : laps) {
    for (int i = 0; i < n; ++i) lap.push_back(s.Process(Revisit(Place(i), rng, 0.9, 10, 6)));
  }
  EXPECT_EQ(s.templates(), 3 * n);
  const int ds = s.params().sequence_length;
  const auto same = [](int i) { return i; };
  EXPECT_GE(RecallShare(laps[1], ds, n, same), 0.95);
  EXPECT_GE(RecallShare(laps[2], ds, n, same), 0.95);
  int from_lap2 = 0;  // recalls whose best template is lap 2's
  for (int i = ds; i < n; ++i) from_lap2 += laps[2][i].best_id >= n ? 1 : 0;
  EXPECT_GT(from_lap2, 0) << "lap 2 templates were candidates and reported as lap 1's places";
}

TEST(SeqSlam, DeterministicAndColourInvariant) {
  SeqSlam a{SeqSlamParams{}}, b{SeqSlamParams{}}, colour{SeqSlamParams{}};
  std::mt19937 rng(21);
  int recalls = 0;
  for (int lap = 0; lap < 2; ++lap) {
    for (int p = 0; p < kRoute; ++p) {
      const cv::Mat frame = lap == 0 ? Place(p) : Revisit(Place(p), rng);
      cv::Mat bgr;
      cv::cvtColor(frame, bgr, cv::COLOR_GRAY2BGR);
      const SeqSlamMatch x = a.Process(frame), y = b.Process(frame), z = colour.Process(bgr);
      for (const SeqSlamMatch* o : {&y, &z}) {
        EXPECT_EQ(x.frame, o->frame);
        EXPECT_EQ(x.place_id, o->place_id);
        EXPECT_EQ(x.new_place, o->new_place);
        EXPECT_EQ(x.matched, o->matched);
        EXPECT_EQ(x.best_id, o->best_id);
        EXPECT_TRUE(x.score == o->score || (std::isnan(x.score) && std::isnan(o->score)));
        EXPECT_TRUE(x.ratio == o->ratio || (std::isnan(x.ratio) && std::isnan(o->ratio)));
      }
      recalls += x.matched ? 1 : 0;
    }
  }
  EXPECT_GT(recalls, kRoute / 2);  // the comparison covered recalls, not only new places
  EXPECT_EQ(a.templates(), b.templates());
  EXPECT_EQ(a.MemoryBytes(), b.MemoryBytes());
}

}  // namespace
}  // namespace ratslam
