// What a real small camera does to the light it is given, beyond the ideal render: lens shading,
// motion blur over the exposure, auto-exposure that lags behind the scene, and compression on the
// way to the receiver. Each camera of a scenario sets them (CameraSpec::effects); every effect is
// off by default, and a camera with none on gives the same bytes as before they existed.
//
// The order is fixed (docs/camera_effects.md):
//   1. lens      vignetting: I *= 1 - s (1 - cos^4 theta), theta the pixel ray's angle off axis
//   2. exposure  motion blur: the mean of sub-frame renders spread over exposure_ms, the camera
//                moved along its velocity at the frame; then the auto-exposure gain g (below)
//   -> rounded once to 8 bits (saturating)
//   3. sensor    read noise and fixed gain (CameraNoiseConfig, faults.h)
//   4. transfer  JPEG at a quality, then the analog video link (line jitter, chroma bleed, noise)
//   5. link      the radio link's faults (drops, tearing, snow, ...; faults.h)
//
// Auto-exposure: the camera meters the frame it just took (mean luma before gain, m_k) and moves
// its gain towards g* = clamp(target / m, gain_min, gain_max) as a first-order lag,
//   g_{k+1} = g* (m_k) + (g_k - g* (m_k)) exp(-(t_{k+1} - t_k) / tau),
// so a lights-off event darkens the next frames until the gain has caught up (~3 tau). The first
// frame is exposed at its own g* (the camera had settled before the run).
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include <opencv2/core.hpp>

#include "ratsim/sim/renderer.h"

namespace ratsim::sim {

struct VignettingConfig {
  // 0: off; 1: the full cos^4 falloff of a thin lens; values between scale the darkening.
  double strength = 0;
};

struct MotionBlurConfig {
  double exposure_ms = 0;  // 0: off (one instantaneous render)
  int sub_frames = 5;      // renders averaged over the exposure (>= 2 when on)
};

struct AutoExposureConfig {
  bool enabled = false;
  double target_mean = 110;     // mean luma the controller aims for, 8-bit units
  double time_constant_s = 0.5;  // tau of the first-order lag
  double gain_min = 0.25;
  double gain_max = 8;
};

struct JpegConfig {
  int quality = 0;  // 0: off; 1-100 as OpenCV's IMWRITE_JPEG_QUALITY
};

// A composite video link (the aerial papers' 5.8 GHz analogue transmitter): each line starts a
// little early or late (a whole-pixel shift, Gaussian with line_jitter_px), the chroma carrier's
// narrow band smears colour along the lines (Gaussian blur of Cr and Cb, chroma_bleed_px), and
// the receiver adds noise to luma (noise_sigma, 8-bit units).
struct AnalogVideoConfig {
  bool enabled = false;
  double noise_sigma = 4;
  double chroma_bleed_px = 2;
  double line_jitter_px = 0.7;
};

struct CameraEffectsConfig {
  VignettingConfig vignetting;
  MotionBlurConfig motion_blur;
  AutoExposureConfig auto_exposure;
  JpegConfig jpeg;
  AnalogVideoConfig analog_video;
  // Whether any effect is on (else the frame is the render itself).
  bool any() const;
};

// Per-pixel lens gain, CV_32FC1: 1 - strength (1 - cos^4 theta), theta the angle of the pixel's
// ray off the optical axis through the image centre ((w - 1) / 2, (h - 1) / 2). Pinhole:
// tan theta = r / focal_px; equidistant (fisheye): theta = r / focal_px.
cv::Mat VignetteGain(int width, int height, double focal_px, bool equidistant, double strength);

// The camera's pose `dt_s` after `view` (negative: before) when it moves at constant linear
// velocity `v_world_m_per_s` and angular velocity `w_world_rad_per_s` (world axes, about the
// camera's position). For the sub-frames of an exposure.
CameraView MovedView(const CameraView& view, const std::array<double, 3>& v_world_m_per_s,
                     const std::array<double, 3>& w_world_rad_per_s, double dt_s);

// Offsets of the sub-frame renders from the frame time, centred on it: (k + 0.5) / n - 0.5 of the
// exposure for k = 0..n-1 (the frame's ground-truth pose is the middle of the exposure).
std::vector<double> SubFrameOffsets_s(const MotionBlurConfig& config);

// Mean luma (0.114 B + 0.587 G + 0.299 R) of a BGR image of any depth, in its own units.
double MeanLuma(const cv::Mat& bgr);

class AutoExposure {
 public:
  explicit AutoExposure(const AutoExposureConfig& config) : config_(config) {}
  // The gain of the frame at time_s whose scene (before gain) has mean luma scene_mean; the
  // controller had only the previous frames' means when it set it.
  double GainFor(double time_s, double scene_mean);
  // The gain the controller aims for at a scene mean.
  double Desired(double scene_mean) const;

 private:
  AutoExposureConfig config_;
  bool started_ = false;
  double gain_ = 1;
  double last_time_s_ = 0;
  double last_mean_ = 0;
};

// Step 1 on a linear image (CV_32FC3, 8-bit units; the mean of the sub-frames), in place:
// every channel times the lens gain (VignetteGain).
void ApplyLensGain(const cv::Mat& lens_gain, cv::Mat* linear_bgr);
// The end of step 2: linear times the exposure gain, rounded to CV_8UC3 (saturating).
cv::Mat ExposeFrame(const cv::Mat& linear_bgr, double exposure_gain);

// JPEG round trip at `quality` (1-100), in place.
void ApplyJpeg(int quality, cv::Mat* bgr);

// The analog link, in place; draws from `rng` in a fixed order (each line's jitter, then one
// seed of the per-pixel noise stream, drawn row by row). The noise is approximately Gaussian
// (a sum of four uniforms, bounded at 3.46 sigma, as the camera read noise).
void ApplyAnalogVideo(const AnalogVideoConfig& config, cv::Mat* bgr, std::mt19937_64& rng);

}  // namespace ratsim::sim
