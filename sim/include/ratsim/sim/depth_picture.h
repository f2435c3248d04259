// A depth image for people to look at.
#pragma once

#include <opencv2/core.hpp>

namespace ratsim::sim {

// Colour-maps metric depth (CV_32FC1) to CV_8UC3 BGR: near (min_m) warm red, far (max_m) dark
// blue (OpenCV's turbo map), clamped outside the range; non-finite or <= 0 (no surface) black.
// Throws SimError unless 0 <= min_m < max_m and depth is CV_32FC1.
cv::Mat WriteDepthPicture(const cv::Mat& depth_m, double min_m, double max_m);

}  // namespace ratsim::sim
