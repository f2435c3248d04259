#include "ratslam/template_search.h"

#include <gtest/gtest.h>

#include <cstring>
#include <opencv2/imgproc.hpp>
#include <random>

#include "ratslam/view_templates.h"

namespace ratslam {
namespace {

// Template-scale parameters (no blur, 32x32 in): the tests set template pixels directly.
ViewTemplateParams Params(int offset_range_px = 4) {
  ViewTemplateParams p;
  p.blur_radius_px = 0;
  p.offset_range_px = offset_range_px;
  p.subframe_px = 32 - 2 * offset_range_px;
  return p;
}

cv::Mat Smooth(std::mt19937& rng, double contrast) {
  cv::Mat coarse(7, 7, CV_32F);
  std::uniform_real_distribution<float> u(0.f, 255.f);
  for (int i = 0; i < 49; ++i) coarse.at<float>(i / 7, i % 7) = u(rng);
  cv::Mat big, out;
  cv::resize(coarse, big, cv::Size(32, 32), 0, 0, cv::INTER_CUBIC);
  big.convertTo(out, CV_8U, contrast, 127.5 * (1 - contrast));
  return out;
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void ExpectSameMatch(const ViewTemplates& vt, const TemplateSearch& search, const PreparedFrame& f,
                     const char* what) {
  double brute_ratio = 0, fast_ratio = 0;
  const TemplateMatch a = vt.Match(f, &brute_ratio);
  const TemplateMatch b = search.Match(vt, f, &fast_ratio);
  EXPECT_EQ(b.best_id, a.best_id) << what;
  EXPECT_EQ(b.shift_x_px, a.shift_x_px) << what;
  EXPECT_EQ(b.shift_y_px, a.shift_y_px) << what;
  EXPECT_TRUE(SameBits(b.score, a.score)) << what << ": " << b.score << " vs " << a.score;
  EXPECT_TRUE(SameBits(b.threshold, a.threshold)) << what;
  EXPECT_TRUE(SameBits(fast_ratio, brute_ratio)) << what;
}

TEST(TemplateSearch, HandMadeTiesGoToTheSmallestIdAsInOrder) {
  // Templates 0..4: two identical pairs and a flat one; the frame equals the second pair. The
  // in-order search keeps the first of equal ratios, the accelerated one must too, although it
  // matches the template with the smallest lower bound first. Random templates after them make
  // the store large enough for the indexed search.
  ViewTemplates vt(Params());
  std::mt19937 rng(1);
  const cv::Mat a = Smooth(rng, 1.0), b = Smooth(rng, 1.0);
  for (const cv::Mat& image : {a, b, cv::Mat(32, 32, CV_8U, cv::Scalar(128)), b, a}) {
    vt.Learn(vt.Prepare(image), 0);
  }
  while (vt.size() < TemplateSearch::kMinIndexedTemplates) vt.Learn(vt.Prepare(Smooth(rng, 1.0)), 0);
  TemplateSearch search(vt.params());
  search.Sync(vt);
  ASSERT_EQ(search.size(), TemplateSearch::kMinIndexedTemplates);
  ExpectSameMatch(vt, search, vt.Prepare(b), "frame = template 1 = template 3");
  EXPECT_EQ(search.Match(vt, vt.Prepare(b)).best_id, 1);
  EXPECT_EQ(search.Match(vt, vt.Prepare(b)).score, 0.0);
  // Shifted content: the best shift is the first in the shift order with the smallest SAD.
  cv::Mat shifted;
  cv::warpAffine(a, shifted, cv::Mat_<double>({2, 3}, {1, 0, 2, 0, 1, -1}), a.size(),
                 cv::INTER_NEAREST, cv::BORDER_REPLICATE);
  ExpectSameMatch(vt, search, vt.Prepare(shifted), "shifted template 0");
  // No templates: nothing matches, the ratio is infinite.
  ViewTemplates empty(Params());
  TemplateSearch none(empty.params());
  none.Sync(empty);
  ExpectSameMatch(empty, none, vt.Prepare(a), "no templates");
}

TEST(TemplateSearch, SameAsInOrderSearchOnSeededRandomTemplates) {
  // 2,000 random templates with varied thresholds (expectation raises some), frames that recall
  // (noisy, shifted copies), that match nothing, and low-contrast ones, at both offset ranges.
  for (int sigma : {4, 1}) {
    ViewTemplates vt(Params(sigma));
    std::mt19937 rng(100 + sigma);
    std::vector<cv::Mat> images;
    for (int i = 0; i < 2000; ++i) {
      images.push_back(Smooth(rng, i % 3 == 0 ? 0.3 : 1.0));
      vt.Learn(vt.Prepare(images.back()), i);
    }
    // Vary the thresholds the way Process does: recall a few templates with expectation on.
    for (int k = 0; k < 40; ++k) vt.Process(vt.Prepare(images[(k * 37) % 2000]), 2000 + k);
    TemplateSearch search(vt.params());
    search.Sync(vt);
    ASSERT_EQ(search.size(), vt.size());
    std::normal_distribution<float> noise(0.f, 4.f);
    int pruned = 0;
    for (int k = 0; k < 60; ++k) {
      cv::Mat frame;
      if (k % 3 == 0) {
        frame = Smooth(rng, 1.0);  // novel
      } else {
        const cv::Mat& src = images[(k * 101) % images.size()];
        const int dx = k % 5 - 2, dy = (k / 5) % 3 - 1;
        cv::warpAffine(src, frame, cv::Mat_<double>({2, 3}, {1, 0, double(dx), 0, 1, double(dy)}),
                       src.size(), cv::INTER_NEAREST, cv::BORDER_REPLICATE);
        cv::Mat n(frame.size(), CV_32F);
        for (int i = 0; i < 32 * 32; ++i) n.at<float>(i / 32, i % 32) = noise(rng);
        cv::Mat f32;
        frame.convertTo(f32, CV_32F);
        cv::Mat(f32 + n).convertTo(frame, CV_8U);
      }
      const std::string what = "sigma " + std::to_string(sigma) + " frame " + std::to_string(k);
      ExpectSameMatch(vt, search, vt.Prepare(frame), what.c_str());
      pruned += vt.size() - search.last_exact();
    }
    // The coarse bound alone must spare a good share of the exact SADs.
    if (__builtin_cpu_supports("avx2")) {
      EXPECT_GT(pruned, 60 * 2000 / 4) << "bounds cut little";
    }
  }
}

TEST(TemplateSearch, SyncAddsOnlyNewTemplates) {
  ViewTemplates vt(Params());
  std::mt19937 rng(3);
  TemplateSearch search(vt.params());
  // 150, 300, 450 templates: below and above the size where the index takes over.
  for (int round = 0; round < 3; ++round) {
    for (int i = 0; i < 150; ++i) vt.Learn(vt.Prepare(Smooth(rng, 1.0)), i);
    search.Sync(vt);
    EXPECT_EQ(search.size(), vt.size());
    ExpectSameMatch(vt, search, vt.Prepare(Smooth(rng, 1.0)), "after a sync");
  }
}

TEST(TemplateSearch, MatchingAStoreItWasNotSyncedWithThrows) {
  ViewTemplates vt(Params());
  std::mt19937 rng(4);
  TemplateSearch search(vt.params());
  search.Sync(vt);
  vt.Learn(vt.Prepare(Smooth(rng, 1.0)), 0);
  EXPECT_THROW(search.Match(vt, vt.Prepare(Smooth(rng, 1.0))), std::logic_error);
}

TEST(TemplateSearch, ProcessWithTheSearchIsProcessWithout) {
  // Two stores fed the same 900 frames, one matching through a TemplateSearch: every decision,
  // score and shift, and every threshold expectation moved, must be the same bits. The frames
  // revisit earlier images (noisy, shifted) so that recalls prime thresholds, and the store grows
  // past kMinIndexedTemplates.
  ViewTemplateParams p = Params();
  p.default_threshold = 0.05;
  p.corrupted_gate = false;  // consecutive frames are unrelated images here
  ViewTemplates plain(p), fast(p);
  TemplateSearch search(p);
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.f, 3.f);
  std::vector<cv::Mat> seen;
  int recalls = 0;
  for (int k = 0; k < 900; ++k) {
    cv::Mat frame;
    if (k < 400 || k % 2 == 0) {
      frame = Smooth(rng, 1.0);
      seen.push_back(frame);
    } else {
      const cv::Mat& src = seen[(k * 7919) % seen.size()];
      cv::warpAffine(src, frame, cv::Mat_<double>({2, 3}, {1, 0, double(k % 3 - 1), 0, 1, 0}),
                     src.size(), cv::INTER_NEAREST, cv::BORDER_REPLICATE);
      cv::Mat n(frame.size(), CV_32F), f32;
      for (int i = 0; i < 32 * 32; ++i) n.at<float>(i / 32, i % 32) = noise(rng);
      frame.convertTo(f32, CV_32F);
      cv::Mat(f32 + n).convertTo(frame, CV_8U);
    }
    const TemplateMatch a = plain.Process(plain.Prepare(frame), k);
    const TemplateMatch b = fast.Process(fast.Prepare(frame), k, &search);
    ASSERT_EQ(b.id, a.id) << "frame " << k;
    ASSERT_EQ(b.learnt, a.learnt) << "frame " << k;
    ASSERT_EQ(b.best_id, a.best_id) << "frame " << k;
    ASSERT_TRUE(SameBits(b.score, a.score)) << "frame " << k;
    ASSERT_EQ(b.shift_x_px, a.shift_x_px) << "frame " << k;
    ASSERT_EQ(b.shift_y_px, a.shift_y_px) << "frame " << k;
    if (!a.learnt && a.id >= 0) ++recalls;
  }
  ASSERT_EQ(fast.size(), plain.size());
  EXPECT_GT(plain.size(), TemplateSearch::kMinIndexedTemplates);
  EXPECT_GT(recalls, 100);
  for (int i = 0; i < plain.size(); ++i) ASSERT_TRUE(SameBits(fast.threshold(i), plain.threshold(i)));
}

}  // namespace
}  // namespace ratslam
