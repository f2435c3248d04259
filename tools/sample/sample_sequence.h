// Built-in sample for `ratsim replay`: a small, deterministic, simulator-free synthetic image
// sequence of a ground vehicle driving laps of a closed route inside a walled arena.
//
// Every pixel is ray cast analytically (no OpenGL, no simulator): a textured ground plane
// (seeded multi-scale value noise, material patches, a gravel track along the route, scattered
// discs), 3.5 m high arena walls of varied panels (seeded designs, some occurring more than
// once, like real places), a dozen seeded pillars away from the route and a sky gradient with
// faint clouds. Textures are band-limited by the pixel footprint, so nothing shimmers from frame
// to frame. Everything random is drawn from std::mt19937_64 or a hash of (seed, coordinates):
// the same options give byte-identical files (with the same build).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

namespace ratsim {

struct SampleOptions {
  uint64_t seed = 1;
  int laps = 2;                          // the route is driven this many times
  int width_px = 240, height_px = 200;   // aerial preset's odometry resolution
  double frame_rate_hz = 10;
  double speed_m_per_s = 4;              // nominal; varies a little along and between laps (seeded)
  double lateral_jitter_m = 0.3;         // lateral offset from the route centre line (seeded,
                                         // smooth along the lap, different on every lap)
  double odometry_noise = 0.02;          // relative noise on wheel odometry (seeded)
};

struct SampleSequence {  // what was written
  int frames = 0;
  double route_length_m = 0;  // centre-line distance driven: laps * lap_length_m
  double lap_length_m = 0;    // centre-line length of one lap
  double yaw_gain_deg_per_px = 0;   // VO gains that match the camera
  double speed_gain_m_per_px = 0;   // measured on rendered forward steps (see README.txt)
  double speed_gain_formula_m_per_px = 0;  // h / sin^2(beta) * f / (f^2 + u^2) at patch B's
                                           // centre row, for reference
  double patch_a_center_y = 0;      // VO patch rows (fractions of the height) the gains are for
  double patch_b_center_y = 0;
};

// Ground-truth pose of the vehicle at one frame: x, y in metres, yaw in radians (CCW from +x).
struct SamplePose {
  double timestamp_s = 0;
  double x_m = 0, y_m = 0, yaw_rad = 0;
  double distance_m = 0;  // centre-line distance driven since the start (lap = distance / lap)
};

// Writes into out_dir (created if missing):
//   images/000000.png ...   8-bit BGR PNG, width_px x height_px
//   groundtruth.txt         TUM "timestamp tx ty tz qx qy qz qw", '#' header line; vehicle frame
//                           on the ground (tz = 0), yaw-only quaternion
//   odometry.csv            "timestamp_s,translation_m,rotation_rad", one row per frame: noisy
//                           wheel odometry since the previous frame, first row 0,0
//   params.json             {"odometry": {...}} VO gains and patch rows matching the camera
//   README.txt              what all of this is
// Everything goes to out_dir/.partial-XXXX first and is moved into place at the end, so a
// failure leaves nothing half-written (an earlier sample in out_dir is replaced only then).
// Throws std::invalid_argument on bad options, std::runtime_error on I/O errors.
SampleSequence WriteSample(const SampleOptions& options, const std::filesystem::path& out_dir);

// Renders one frame (CV_8UC3, BGR) at a given ground-truth pose (for tests): x, y in metres,
// yaw in radians (CCW from +x).
cv::Mat RenderSampleFrame(const SampleOptions& options, double x_m, double y_m, double yaw_rad);

// The same renderer, kept for many frames (the world is built once). Thread-safe to call.
class SampleRenderer {
 public:
  explicit SampleRenderer(const SampleOptions& options);
  ~SampleRenderer();
  SampleRenderer(SampleRenderer&&) noexcept;
  SampleRenderer& operator=(SampleRenderer&&) noexcept;
  // Renders into *out (reallocated only when its size or type differs).
  void Render(double x_m, double y_m, double yaw_rad, cv::Mat* out) const;
  cv::Mat Render(double x_m, double y_m, double yaw_rad) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The poses WriteSample renders, one per frame (no files written).
std::vector<SamplePose> SampleTrajectory(const SampleOptions& options);

// Centre-line pose at distance s along one lap (s wraps), without the lateral jitter.
SamplePose SampleRoutePose(double s_m);

// The gains and patch rows WriteSample puts into params.json (no files written; renders a few
// dozen frames to measure the speed gain).
SampleSequence SampleCameraGains(const SampleOptions& options);

}  // namespace ratsim
