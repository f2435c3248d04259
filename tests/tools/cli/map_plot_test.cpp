#include "report/map_plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "test_util.h"

namespace ratsim {
namespace {

TEST(FitSimilarity, RecoversKnownTransform) {
  const Similarity2 truth{2.5, 0.7, -3.0, 4.0};
  std::vector<std::array<double, 2>> a = {{0, 0}, {1, 0}, {3, 2}, {-1, 5}, {2, -2}};
  std::vector<std::array<double, 2>> b;
  for (const auto& p : a) b.push_back(truth.Apply(p[0], p[1]));
  const Similarity2 fit = FitSimilarity(a, b);
  EXPECT_NEAR(fit.scale, 2.5, 1e-9);
  EXPECT_NEAR(fit.angle_rad, 0.7, 1e-9);
  EXPECT_NEAR(fit.tx, -3.0, 1e-9);
  EXPECT_NEAR(fit.ty, 4.0, 1e-9);
}

TEST(FitSimilarity, DegenerateInputIsIdentity) {
  const Similarity2 fit = FitSimilarity({{1, 1}}, {{5, 5}});
  EXPECT_EQ(fit.scale, 1);
  EXPECT_EQ(fit.angle_rad, 0);
}

TEST(DrawExperienceMap, WritesPicture) {
  testing::ScratchDir d;
  ratslam::ExperienceMap map(ratslam::ExperienceMapParams{});
  map.Create({}, 0);
  map.Integrate(5, 0);
  map.Create({}, 1);
  DrawExperienceMap(map, {}, {{0, 0}, {5, 0}}, d / "map.png", 400);
  const cv::Mat img = cv::imread((d / "map.png").string());
  ASSERT_EQ(img.size(), cv::Size(400, 400));
  // Something other than the white background was drawn.
  EXPECT_LT(cv::mean(img)[0], 254.9);
}

}  // namespace
}  // namespace ratsim
