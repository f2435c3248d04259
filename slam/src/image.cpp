#include "ratslam/image.h"

#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace ratslam {

cv::Mat ToGray(const cv::Mat& image, int width, int height) {
  if (image.empty()) throw std::invalid_argument("empty image");
  if (image.depth() != CV_8U) {
    throw std::invalid_argument("unsupported image depth (need 8-bit), type " +
                                std::to_string(image.type()));
  }
  cv::Mat gray;
  switch (image.channels()) {
    case 1: gray = image; break;
    case 3: cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY); break;
    case 4: cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY); break;
    default:
      throw std::invalid_argument("unsupported channel count " + std::to_string(image.channels()));
  }
  if (gray.cols == width && gray.rows == height) return gray.clone();
  cv::Mat out;
  cv::resize(gray, out, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  return out;
}

cv::Mat NormaliseMean(const cv::Mat& gray) {
  CV_Assert(gray.type() == CV_8U);
  const double mean = cv::mean(gray)[0];
  cv::Mat out;
  if (mean < 1e-9) {
    out = cv::Mat(gray.size(), CV_8U, cv::Scalar(128));
  } else {
    gray.convertTo(out, CV_8U, 127.5 / mean);  // rounds and saturates
  }
  return out;
}

double Contrast(const cv::Mat& gray) {
  cv::Scalar mean, stddev;
  cv::meanStdDev(gray, mean, stddev);
  return stddev[0] / 255.0;
}

}  // namespace ratslam
