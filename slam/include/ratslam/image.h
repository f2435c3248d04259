// Image preparation shared by visual odometry and templates.
#pragma once

#include <opencv2/core.hpp>

namespace ratslam {

// Any 8-bit 1-, 3- or 4-channel image (BGR order, as OpenCV reads it) -> 8-bit grayscale resized
// to width x height with area averaging. Throws std::invalid_argument on an empty image or an
// unsupported type.
cv::Mat ToGray(const cv::Mat& image, int width, int height);

// Scales an 8-bit image so that its mean intensity is 50 % (127.5), saturating at 255. A black
// image (mean 0) becomes uniform 50 % grey. Returns CV_8U.
cv::Mat NormaliseMean(const cv::Mat& gray);

// Standard deviation of intensities, in [0, 1] units.
double Contrast(const cv::Mat& gray);

}  // namespace ratslam
