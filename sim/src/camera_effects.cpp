#include "ratsim/sim/camera_effects.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pixel_rng.h"
#include "ratsim/sim/seeded_random.h"

namespace ratsim::sim {

bool CameraEffectsConfig::any() const {
  return vignetting.strength > 0 || motion_blur.exposure_ms > 0 || auto_exposure.enabled ||
         jpeg.quality > 0 || analog_video.enabled;
}

cv::Mat VignetteGain(int width, int height, double focal_px, bool equidistant, double strength) {
  cv::Mat gain(height, width, CV_32FC1);
  const double cx = 0.5 * (width - 1), cy = 0.5 * (height - 1);
  for (int y = 0; y < height; ++y) {
    float* row = gain.ptr<float>(y);
    for (int x = 0; x < width; ++x) {
      const double r = std::hypot(x - cx, y - cy);
      const double theta = equidistant ? r / focal_px : std::atan(r / focal_px);
      // Past 90 degrees off axis (a wide fisheye's rim) the falloff stays at its floor.
      const double c = std::cos(std::min(theta, 0.5 * geometry::kPi));
      row[x] = static_cast<float>(1.0 - strength * (1.0 - c * c * c * c));
    }
  }
  return gain;
}

CameraView MovedView(const CameraView& view, const std::array<double, 3>& v, const std::array<double, 3>& w,
                     double dt_s) {
  // Rodrigues: rotate forward and up by |w| dt (signed) about w.
  const double n = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  auto rotate = [&](const std::array<double, 3>& a) {
    if (n == 0 || dt_s == 0) return a;
    const std::array<double, 3> k = {w[0] / n, w[1] / n, w[2] / n};
    const double c = std::cos(n * dt_s), s = std::sin(n * dt_s);
    const std::array<double, 3> kxa = {k[1] * a[2] - k[2] * a[1], k[2] * a[0] - k[0] * a[2],
                                       k[0] * a[1] - k[1] * a[0]};
    const double kda = k[0] * a[0] + k[1] * a[1] + k[2] * a[2];
    std::array<double, 3> out;
    for (int i = 0; i < 3; ++i) out[i] = a[i] * c + kxa[i] * s + k[i] * kda * (1 - c);
    return out;
  };
  CameraView moved = view;
  for (int i = 0; i < 3; ++i) moved.pos_m[i] = view.pos_m[i] + v[i] * dt_s;
  moved.forward = rotate(view.forward);
  moved.up = rotate(view.up);
  return moved;
}

std::vector<double> SubFrameOffsets_s(const MotionBlurConfig& config) {
  std::vector<double> offsets;
  const int n = std::max(1, config.sub_frames);
  for (int k = 0; k < n; ++k) offsets.push_back(((k + 0.5) / n - 0.5) * config.exposure_ms * 1e-3);
  return offsets;
}

double MeanLuma(const cv::Mat& bgr) {
  const cv::Scalar m = cv::mean(bgr);
  return 0.114 * m[0] + 0.587 * m[1] + 0.299 * m[2];
}

double AutoExposure::Desired(double scene_mean) const {
  if (!(scene_mean > 0)) return config_.gain_max;  // black: open up all the way
  return std::clamp(config_.target_mean / scene_mean, config_.gain_min, config_.gain_max);
}

double AutoExposure::GainFor(double time_s, double scene_mean) {
  if (!started_) {
    started_ = true;
    gain_ = Desired(scene_mean);
  } else {
    // The lag acts on what the camera metered last frame.
    const double target = Desired(last_mean_);
    const double dt = std::max(0.0, time_s - last_time_s_);
    gain_ = target + (gain_ - target) * std::exp(-dt / config_.time_constant_s);
  }
  last_time_s_ = time_s;
  last_mean_ = scene_mean;
  return gain_;
}

void ApplyLensGain(const cv::Mat& lens_gain, cv::Mat* linear_bgr) {
  CV_Assert(linear_bgr && linear_bgr->type() == CV_32FC3 && lens_gain.type() == CV_32FC1 &&
            lens_gain.size() == linear_bgr->size());
  for (int y = 0; y < linear_bgr->rows; ++y) {
    auto* row = linear_bgr->ptr<cv::Vec3f>(y);
    const float* g = lens_gain.ptr<float>(y);
    for (int x = 0; x < linear_bgr->cols; ++x) row[x] *= g[x];
  }
}

cv::Mat ExposeFrame(const cv::Mat& linear_bgr, double exposure_gain) {
  CV_Assert(linear_bgr.type() == CV_32FC3);
  cv::Mat out;
  linear_bgr.convertTo(out, CV_8UC3, exposure_gain);
  return out;
}

void ApplyJpeg(int quality, cv::Mat* bgr) {
  CV_Assert(bgr && bgr->type() == CV_8UC3 && quality >= 1 && quality <= 100);
  std::vector<uchar> bytes;
  cv::imencode(".jpg", *bgr, bytes, {cv::IMWRITE_JPEG_QUALITY, quality});
  *bgr = cv::imdecode(bytes, cv::IMREAD_COLOR);
}

void ApplyAnalogVideo(const AnalogVideoConfig& config, cv::Mat* bgr, std::mt19937_64& rng) {
  CV_Assert(bgr && bgr->type() == CV_8UC3);
  const int w = bgr->cols, max_shift = std::max(1, w / 8);
  // 1. Line timing: each row starts whole pixels early or late; the edge pixel fills the gap.
  if (config.line_jitter_px > 0) {
    std::vector<cv::Vec3b> line(w);
    for (int y = 0; y < bgr->rows; ++y) {
      const int shift = std::clamp(static_cast<int>(std::lround(config.line_jitter_px * Gaussian(rng))),
                                   -max_shift, max_shift);
      if (shift == 0) continue;
      auto* row = bgr->ptr<cv::Vec3b>(y);
      for (int x = 0; x < w; ++x) line[x] = row[std::clamp(x - shift, 0, w - 1)];
      std::copy(line.begin(), line.end(), row);
    }
  }
  if (!(config.chroma_bleed_px > 0) && !(config.noise_sigma > 0)) return;
  // 2. The narrow chroma band: colour smears along the lines, luma keeps its detail.
  cv::Mat ycrcb;
  cv::cvtColor(*bgr, ycrcb, cv::COLOR_BGR2YCrCb);
  std::vector<cv::Mat> ch;
  cv::split(ycrcb, ch);
  if (config.chroma_bleed_px > 0) {
    const int k = 2 * static_cast<int>(std::ceil(3 * config.chroma_bleed_px)) + 1;
    for (int c = 1; c <= 2; ++c) {
      cv::GaussianBlur(ch[c], ch[c], cv::Size(k, 1), config.chroma_bleed_px, 0, cv::BORDER_REPLICATE);
    }
  }
  // 3. Receiver noise on luma, row by row, from the cheap per-pixel stream (seeded from rng).
  if (config.noise_sigma > 0) {
    detail::PixelRng noise(rng);
    for (int y = 0; y < ch[0].rows; ++y) {
      uchar* row = ch[0].ptr<uchar>(y);
      for (int x = 0; x < ch[0].cols; ++x) {
        row[x] = cv::saturate_cast<uchar>(row[x] + config.noise_sigma * noise.Gaussian());
      }
    }
  }
  cv::merge(ch, ycrcb);
  cv::cvtColor(ycrcb, *bgr, cv::COLOR_YCrCb2BGR);
}

}  // namespace ratsim::sim
