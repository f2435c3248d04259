#include "report/map_plot.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/png_file.h"

namespace ratsim {

void DrawExperienceMap(const ratslam::ExperienceMap& map, const Similarity2& align,
                       const std::vector<std::array<double, 2>>& truth,
                       const std::filesystem::path& png, int size_px) {
  std::vector<std::array<double, 2>> nodes;
  for (const auto& e : map.experiences()) nodes.push_back(align.Apply(e.x_m, e.y_m));
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  using Points = std::vector<std::array<double, 2>>;
  for (const Points* set : {static_cast<const Points*>(&nodes), &truth}) {
    for (const auto& p : *set) {
      x0 = std::min(x0, p[0]); x1 = std::max(x1, p[0]);
      y0 = std::min(y0, p[1]); y1 = std::max(y1, p[1]);
    }
  }
  if (x0 > x1) x0 = y0 = -1, x1 = y1 = 1;
  const double span = std::max({x1 - x0, y1 - y0, 1e-6});
  const int margin = 40;
  const double px_per_m = (size_px - 2 * margin) / span;
  // Image y grows downward; the map's y grows upward.
  auto to_px = [&](const std::array<double, 2>& p) {
    return cv::Point(static_cast<int>(std::lround(margin + (p[0] - x0) * px_per_m)),
                     static_cast<int>(std::lround(size_px - margin - (p[1] - y0) * px_per_m)));
  };
  cv::Mat img(size_px, size_px, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t i = 1; i < truth.size(); ++i) {
    cv::line(img, to_px(truth[i - 1]), to_px(truth[i]), cv::Scalar(190, 190, 190), 3, cv::LINE_AA);
  }
  for (const auto& l : map.links()) {
    cv::line(img, to_px(nodes[l.from]), to_px(nodes[l.to]), cv::Scalar(200, 90, 20), 1, cv::LINE_AA);
  }
  for (const auto& p : nodes) cv::circle(img, to_px(p), 2, cv::Scalar(30, 30, 220), cv::FILLED, cv::LINE_AA);
  // Scale bar: a round number of metres near a fifth of the width.
  const double target = span / 5;
  const double pow10 = std::pow(10.0, std::floor(std::log10(target)));
  double bar_m = pow10;
  for (double f : {2.0, 5.0, 10.0}) if (f * pow10 <= target) bar_m = f * pow10;
  const int bar_px = static_cast<int>(bar_m * px_per_m);
  cv::line(img, {margin, size_px - 15}, {margin + bar_px, size_px - 15}, cv::Scalar(0, 0, 0), 2);
  cv::putText(img, fmt::format("{:g} m", bar_m), {margin + bar_px + 8, size_px - 10},
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  const std::string title =
      fmt::format("experience map: {} experiences, {} links{}", map.size(), map.links().size(),
                  truth.empty() ? "" : " (grey: ground truth, map aligned to it)");
  cv::putText(img, title, {10, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  WritePng(png, img);
}

}  // namespace ratsim
