// Wide-angle (fisheye) cameras: a pinhole cannot see 170 degrees (Milford et al. 2011's quadrotor
// cameras), so the rig renders up to five 90-degree pinhole faces of a cube around the camera and
// remaps them to an equidistant fisheye image, r = f * theta, with OpenCV. Of each face only the
// rectangle the output's pixels sample is rendered (an off-axis view of the same pixel grid), and
// faces no output pixel looks through are not rendered at all.
#pragma once

#include <array>
#include <vector>

#include <opencv2/core.hpp>

#include "ratsim/geometry/vector.h"
#include "ratsim/sim/renderer.h"

namespace ratsim::sim {

struct FisheyeModel {
  int width_px = 240;
  int height_px = 200;
  double fov_deg = 170;  // across the image width; the height sees proportionally less
  int face_px = 0;       // side of each cube face; 0: 2 f, so the centre keeps full resolution
  // Render only the sampled rectangle of each face (same pixels; the side faces of a 170-degree
  // rig need about half of theirs). false renders whole faces, for comparison.
  bool crop_faces = true;

  // Focal length of the equidistant model, pixels per radian.
  double focal_px() const;
};

class FisheyeRig {
 public:
  // Throws SimError for sizes < 8 px or a field of view outside (0, 360).
  explicit FisheyeRig(const FisheyeModel& model);

  // Renders the fisheye image seen from `view` (pos, forward, up; its fovy is ignored). bgr is
  // black and depth_m +inf outside the image circle; depth_m is the range along each pixel's ray
  // (a fisheye has no image plane to measure depth against).
  Frame Render(Renderer& renderer, const World& world, const CameraView& view,
               const RenderOptions& options = {}) const;

  // Direction of pixel (col, row) in the camera frame (x right, y up, z forward), unit length;
  // false outside the field of view. Pixel centres at integer + 0.5.
  bool PixelRay(double col, double row, std::array<double, 3>* dir) const;
  // Pixels inside the field of view (CV_8U, 255 inside).
  const cv::Mat& mask() const { return mask_; }
  int faces_rendered() const;
  // Pixels rendered per image, summed over the faces (their cropped rectangles).
  int face_pixels_rendered() const;
  const FisheyeModel& model() const { return model_; }

 private:
  struct Face {
    geometry::Vector3 forward, up, right;  // in the camera frame
    bool used = false;
    cv::Rect crop;  // in face pixels (0..face_px), the part rendered
  };
  FisheyeModel model_;
  int face_px_;
  std::array<Face, 5> faces_;
  cv::Mat map_x_, map_y_;  // into the atlas of faces side by side
  cv::Mat ray_scale_;      // |(x_f, y_f, 1)|: face depth -> range along the ray
  cv::Mat mask_;
};

}  // namespace ratsim::sim
