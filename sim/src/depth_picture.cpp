#include "ratsim/sim/depth_picture.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "ratsim/sim/world.h"

namespace ratsim::sim {

cv::Mat WriteDepthPicture(const cv::Mat& depth_m, double min_m, double max_m) {
  if (depth_m.type() != CV_32FC1) throw SimError("depth picture: depth must be CV_32FC1");
  if (!(min_m >= 0 && max_m > min_m && std::isfinite(max_m))) {
    throw SimError("depth picture: need 0 <= min_m < max_m");
  }
  cv::Mat index(depth_m.size(), CV_8UC1);
  cv::Mat valid(depth_m.size(), CV_8UC1);
  for (int r = 0; r < depth_m.rows; ++r) {
    const float* z = depth_m.ptr<float>(r);
    unsigned char* idx = index.ptr<unsigned char>(r);
    unsigned char* ok = valid.ptr<unsigned char>(r);
    for (int c = 0; c < depth_m.cols; ++c) {
      const double d = z[c];
      ok[c] = std::isfinite(d) && d > 0 ? 255 : 0;
      const double t = ok[c] ? std::clamp((d - min_m) / (max_m - min_m), 0.0, 1.0) : 1.0;
      // Turbo runs blue (0) to red (255): invert so that near is warm.
      idx[c] = static_cast<unsigned char>(std::lround(255.0 * (1.0 - t)));
    }
  }
  cv::Mat picture;
  cv::applyColorMap(index, picture, cv::COLORMAP_TURBO);
  picture.setTo(cv::Scalar(0, 0, 0), valid == 0);
  return picture;
}

}  // namespace ratsim::sim
