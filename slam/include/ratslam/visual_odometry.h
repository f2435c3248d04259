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
};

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
  // Best content displacement of the patch centred at (cx, cy) fractions.
  void Track(const cv::Mat& current, double cx, double cy, int* dx, int* dy) const;

  VisualOdometryParams params_;
  std::vector<std::pair<int, int>> offsets_;  // (dx, dy) in [-rho, rho]^2 by growing |d|
  cv::Mat previous_;
};

}  // namespace ratslam
