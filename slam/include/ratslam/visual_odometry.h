// Lightweight visual odometry by tracking two fixed patches (Milford et al. 2011, eq. 1-4).
//
// Patch A (yaw) and B (speed) of the current frame, normalised to 50 % mean, are compared with
// the previous frame over offsets in [-rho, rho]^2 by mean absolute difference. The winning
// offset (dx, dy) is the displacement of the image content from the previous to the current
// frame: current(x, y) ~ previous(x - dx, y - dy). Then
//   rotation_rad    = zeta * dx_A   (content moving right = turning left = positive, CCW)
//   translation_m   = v * dy_B      (ground moving down the image = moving forward)
// The paper writes the offset the other way round (eq. 1 shifts the past image), hence its minus
// sign in eq. 4; the quantities are the same.
//
// Texture test: each patch's texture along the axis it measures (PatchTexture) is compared with
// min_patch_texture; a flat patch's motion is not measured but held from the last textured
// frame or set to zero (hold_motion_when_flat).
#pragma once

#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "ratslam/params.h"
#include "ratslam/serialization.h"

namespace ratslam {

// Motion over one frame interval.
struct Odometry {
  double translation_m = 0;
  double rotation_rad = 0;  // positive = counter-clockwise (yaw left)
};

struct VisualOdometryResult {
  Odometry odometry;
  bool valid = false;        // false on the first frame and after Reset()
  int patch_a_dx_px = 0, patch_a_dy_px = 0;
  int patch_b_dx_px = 0, patch_b_dy_px = 0;
  // Texture of the current frame's patches (PatchTexture: A along x, B along y) and whether the
  // texture test rejected them (then the patch's offset is not searched and stays 0).
  double patch_a_texture = 0, patch_b_texture = 0;
  bool patch_a_flat = false, patch_b_flat = false;
};

// Mean absolute difference between neighbouring pixels along x (along_x) or y of the r x r
// window at (x0, y0), divided by the window's mean brightness: 0 for a flat window, at most 2.
// Brightness-invariant, like the mean-normalised patches the search compares.
double PatchTexture(const cv::Mat& gray, int x0, int y0, int r, bool along_x);

class VisualOdometry {
 public:
  explicit VisualOdometry(const VisualOdometryParams& params);

  // gray: CV_8U at the odometry resolution. Compares with the previous frame given here.
  VisualOdometryResult Process(const cv::Mat& gray);
  // Takes gray as the previous frame without measuring motion: the state Process(gray) leaves,
  // without its work (for frames whose motion comes from elsewhere).
  void Observe(const cv::Mat& gray);
  // Forget the previous frame (e.g. after a corrupted frame, so no motion is read across it).
  void Reset() { previous_ = cv::Mat(); }
  const VisualOdometryParams& params() const { return params_; }

  void Save(BinaryWriter& w) const;
  void Load(BinaryReader& r);

 private:
  // Top-left corner of the r x r patch centred at (cx, cy) fractions, clamped so that every
  // offset window stays inside the image.
  void PatchCorner(double cx, double cy, int* x0, int* y0) const;
  // Best content displacement of the patch with top-left corner (x0, y0).
  void Track(const cv::Mat& current, int x0, int y0, int* dx, int* dy) const;

  VisualOdometryParams params_;
  std::vector<std::pair<int, int>> offsets_;  // (dx, dy) in [-rho, rho]^2 by growing |d|
  cv::Mat previous_;
  Odometry last_textured_;  // last motion measured on textured patches (hold_motion_when_flat)
};

}  // namespace ratslam
