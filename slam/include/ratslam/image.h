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

// The same bytes as cv::GaussianBlur(gray, out, Size(ksize, ksize), 0, 0, BORDER_REFLECT) on an
// 8-bit image, several times faster. OpenCV computes 8-bit Gaussian blurs in fixed point (8
// fractional bits per kernel tap, exact integer sums, one rounding at the end), so the result is a
// function of the integer kernel; this computes the same integers with AVX2. Falls back to
// OpenCV for kernels below 9 taps (OpenCV's fixed small kernels), images smaller than the kernel
// and CPUs without AVX2.
cv::Mat GaussianBlurReflect(const cv::Mat& gray, int ksize);

// The same bytes as cv::resize(gray, out, size, 0, 0, INTER_AREA) on an 8-bit image: the same
// area weights in the same float operations in the same order, without OpenCV's per-call thread
// dispatch. Falls back to OpenCV for enlargements and whole-number factors (another algorithm).
cv::Mat ResizeArea(const cv::Mat& gray, cv::Size size);

}  // namespace ratslam
