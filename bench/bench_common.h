// Synthetic inputs shared by the benchmarks: seeded, so every run times the same work.
#pragma once

#include <cstdint>
#include <random>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace ratsim_bench {

// Smooth random 8-bit image: uniform noise on a coarse grid (one value per `cell` pixels),
// upsampled with bicubic interpolation, so it has strong contrast at a scale that survives the
// template blur and downsampling. Same seed, same image.
inline cv::Mat SmoothImage(uint32_t seed, int width, int height, int cell) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 255.f);
  cv::Mat coarse(height / cell + 3, width / cell + 3, CV_32F);
  for (int y = 0; y < coarse.rows; ++y) {
    for (int x = 0; x < coarse.cols; ++x) coarse.at<float>(y, x) = u(rng);
  }
  cv::Mat big, out;
  cv::resize(coarse, big, cv::Size(coarse.cols * cell, coarse.rows * cell), 0, 0, cv::INTER_CUBIC);
  big(cv::Rect(cell, cell, width, height)).convertTo(out, CV_8U);  // saturates
  return out;
}

// image plus Gaussian pixel noise of the given sigma, saturated to 8 bits.
inline cv::Mat AddNoise(const cv::Mat& image, uint32_t seed, double sigma) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.f, static_cast<float>(sigma));
  cv::Mat out(image.size(), CV_8U);
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      out.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(image.at<uint8_t>(y, x) + n(rng));
    }
  }
  return out;
}

}  // namespace ratsim_bench
