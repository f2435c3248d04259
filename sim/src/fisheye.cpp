#include "ratsim/sim/fisheye.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "ratsim/geometry/angles.h"
#include "ratsim/geometry/vector.h"

namespace ratsim::sim {
namespace {

using Vec3 = geometry::Vector3;
using geometry::Cross;
using geometry::Dot;
using geometry::Unit;

}  // namespace

double FisheyeModel::focal_px() const { return 0.5 * width_px / (0.5 * fov_deg * geometry::kPi / 180.0); }

FisheyeRig::FisheyeRig(const FisheyeModel& model) : model_(model) {
  if (model_.width_px < 8 || model_.height_px < 8 || !(model_.fov_deg > 0) ||
      !(model_.fov_deg < 360)) {
    throw SimError("fisheye: need width, height >= 8 px and 0 < fov_deg < 360");
  }
  const double f = model_.focal_px();
  face_px_ = model_.face_px > 0 ? model_.face_px : std::max(8, static_cast<int>(std::lround(2 * f)));
  // Camera frame: x right, y up, z forward. Faces: front, right, left, up, down; each face's
  // right vector is forward x up, as for MuJoCo cameras.
  const Vec3 x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1}, nx{-1, 0, 0}, ny{0, -1, 0}, nz{0, 0, -1};
  const std::array<std::pair<Vec3, Vec3>, 5> bases = {
      std::pair{z, y}, std::pair{x, y}, std::pair{nx, y}, std::pair{y, nz}, std::pair{ny, z}};
  for (size_t i = 0; i < faces_.size(); ++i) {
    faces_[i].forward = bases[i].first;
    faces_[i].up = bases[i].second;
    // MuJoCo's image right is forward x up in world terms; in our right-handed camera frame
    // (x right, y up, z forward) that is the negative of Cross(forward, up).
    const Vec3 c = Cross(faces_[i].forward, faces_[i].up);
    faces_[i].right = {-c[0], -c[1], -c[2]};
  }
  const int w = model_.width_px, h = model_.height_px, n = face_px_;
  map_x_.create(h, w, CV_32F);
  map_y_.create(h, w, CV_32F);
  ray_scale_.create(h, w, CV_32F);
  mask_ = cv::Mat::zeros(h, w, CV_8U);
  // Sampled face pixels: bilinear sampling at (c, r) reads floor(c)..floor(c) + 1.
  std::array<cv::Rect, 5> sampled;
  for (int row = 0; row < h; ++row) {
    for (int col = 0; col < w; ++col) {
      std::array<double, 3> ray;
      float mx = -1, my = -1, scale = 1;
      if (PixelRay(col + 0.5, row + 0.5, &ray)) {
        const Vec3 d = geometry::ToVector3(ray);
        // The face the ray leaves the cube through: largest component along a face normal.
        size_t best = 0;
        for (size_t i = 1; i < faces_.size(); ++i) {
          if (Dot(d, faces_[i].forward) > Dot(d, faces_[best].forward)) best = i;
        }
        Face& face = faces_[best];
        face.used = true;
        const double along = Dot(d, face.forward);
        const double xf = Dot(d, face.right) / along, yf = Dot(d, face.up) / along;
        // Inverse of the pinhole pixel mapping with fovy 90 deg (one pixel = 2 / n at unit
        // distance); clamped so bilinear sampling never reads the neighbouring face of the atlas.
        const double c = std::clamp((xf + 1) * 0.5 * n - 0.5, 0.0, n - 1.0);
        const double r = std::clamp((1 - yf) * 0.5 * n - 0.5, 0.0, n - 1.0);
        mx = static_cast<float>(best * n + c);
        my = static_cast<float>(r);
        // From the coordinates as remap gets them (float), so the crop holds what it reads.
        const int c0 = static_cast<int>(std::floor(static_cast<double>(mx) - best * n));
        const int r0 = static_cast<int>(std::floor(static_cast<double>(my)));
        const cv::Rect touched(c0, r0, std::min(2, n - c0), std::min(2, n - r0));
        sampled[best] = sampled[best].empty() ? touched : (sampled[best] | touched);
        scale = static_cast<float>(std::sqrt(xf * xf + yf * yf + 1));
        mask_.at<uint8_t>(row, col) = 255;
      }
      map_x_.at<float>(row, col) = mx;
      map_y_.at<float>(row, col) = my;
      ray_scale_.at<float>(row, col) = scale;
    }
  }
  for (size_t i = 0; i < faces_.size(); ++i) {
    faces_[i].crop = model_.crop_faces ? sampled[i] : cv::Rect(0, 0, n, n);
  }
}

bool FisheyeRig::PixelRay(double col, double row, std::array<double, 3>* dir) const {
  const double dx = col - 0.5 * model_.width_px;
  const double dy = 0.5 * model_.height_px - row;
  const double theta = std::hypot(dx, dy) / model_.focal_px();
  if (theta > 0.5 * model_.fov_deg * geometry::kPi / 180.0) return false;
  const double phi = std::atan2(dy, dx);
  *dir = {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
  return true;
}

int FisheyeRig::face_pixels_rendered() const {
  int k = 0;
  for (const Face& f : faces_) k += f.used ? f.crop.area() : 0;
  return k;
}

int FisheyeRig::faces_rendered() const {
  int k = 0;
  for (const Face& f : faces_) k += f.used;
  return k;
}

Frame FisheyeRig::Render(Renderer& renderer, const World& world, const CameraView& view,
                         const RenderOptions& options) const {
  // Camera frame -> world: x = right, y = up, z = forward.
  const Vec3 fw = Unit(geometry::ToVector3(view.forward));
  const Vec3 r = Unit(Cross(fw, geometry::ToVector3(view.up)));
  const Vec3 up = Cross(r, fw);
  auto to_world = [&](const Vec3& v) {
    return Vec3{v[0] * r[0] + v[1] * up[0] + v[2] * fw[0], v[0] * r[1] + v[1] * up[1] + v[2] * fw[1],
                v[0] * r[2] + v[1] * up[2] + v[2] * fw[2]};
  };
  const int n = face_px_;
  cv::Mat atlas_bgr(n, n * static_cast<int>(faces_.size()), CV_8UC3, cv::Scalar(0, 0, 0));
  cv::Mat atlas_range(n, n * static_cast<int>(faces_.size()), CV_32F,
                      cv::Scalar(std::numeric_limits<float>::infinity()));
  RenderStats stats;
  for (size_t i = 0; i < faces_.size(); ++i) {
    if (!faces_[i].used) continue;
    CameraView fv;
    fv.pos_m = view.pos_m;
    fv.forward = geometry::ToArray(to_world(faces_[i].forward));
    fv.up = geometry::ToArray(to_world(faces_[i].up));
    fv.fovy_deg = 90;
    // The crop of the 90-degree face's pixel grid: one pixel is 2 / n on the unit plane.
    const cv::Rect& crop = faces_[i].crop;
    const double px = 2.0 / n;
    fv.window = ImageWindow{-1 + px * crop.x, -1 + px * (crop.x + crop.width),
                            1 - px * (crop.y + crop.height), 1 - px * crop.y};
    Frame face = renderer.Render(world, fv, crop.width, crop.height, options);
    stats.geoms_in_scene += face.stats.geoms_in_scene;
    stats.geoms_culled += face.stats.geoms_culled;
    const cv::Rect roi(static_cast<int>(i) * n + crop.x, crop.y, crop.width, crop.height);
    if (!face.bgr.empty()) face.bgr.copyTo(atlas_bgr(roi));
    if (!face.depth_m.empty()) face.depth_m.copyTo(atlas_range(roi));
  }
  Frame out;
  out.stats = stats;
  if (options.rgb) {
    cv::remap(atlas_bgr, out.bgr, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    out.bgr.setTo(cv::Scalar(0, 0, 0), ~mask_);
  }
  if (options.depth) {
    // Depth does not interpolate across object edges: nearest face pixel, then plane -> ray.
    cv::remap(atlas_range, out.depth_m, map_x_, map_y_, cv::INTER_NEAREST, cv::BORDER_CONSTANT,
              cv::Scalar(std::numeric_limits<float>::infinity()));
    out.depth_m = out.depth_m.mul(ray_scale_);
    out.depth_m.setTo(std::numeric_limits<float>::infinity(), ~mask_);
  }
  return out;
}

}  // namespace ratsim::sim
