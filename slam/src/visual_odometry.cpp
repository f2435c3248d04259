#include "ratslam/visual_odometry.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "ratslam/image.h"
#include "ratslam/sad.h"

namespace ratslam {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

// Copies the r x r window at (x0, y0) of image, normalised to 50 % mean, into a padded block.
void PatchBlock(const cv::Mat& image, int x0, int y0, int r, std::vector<uint8_t>* block) {
  const cv::Mat patch = NormaliseMean(image(cv::Rect(x0, y0, r, r)).clone());
  block->assign(PaddedBlockBytes(r * r), 0);
  for (int y = 0; y < r; ++y) {
    std::copy(patch.ptr<uint8_t>(y), patch.ptr<uint8_t>(y) + r, block->data() + y * r);
  }
}

}  // namespace

VisualOdometry::VisualOdometry(const VisualOdometryParams& params) : params_(params) {}

void VisualOdometry::Track(const cv::Mat& current, double cx, double cy, int* dx, int* dy) const {
  const int r = params_.patch_size_px;
  const int rho = params_.offset_range_px;
  // Keep the patch and every offset window inside the image.
  const int x0 = std::clamp(static_cast<int>(std::lround(cx * current.cols)) - r / 2, rho,
                            current.cols - r - rho);
  const int y0 = std::clamp(static_cast<int>(std::lround(cy * current.rows)) - r / 2, rho,
                            current.rows - r - rho);
  std::vector<uint8_t> cur, past;
  PatchBlock(current, x0, y0, r, &cur);
  uint32_t best = UINT32_MAX;
  *dx = 0;
  *dy = 0;
  // current(x) ~ previous(x - d): compare the current patch with the previous frame at -d.
  // Offsets are visited by growing |d| so ties go to the smallest motion.
  std::vector<std::pair<int, int>> offsets;
  for (int oy = -rho; oy <= rho; ++oy)
    for (int ox = -rho; ox <= rho; ++ox) offsets.emplace_back(ox, oy);
  std::stable_sort(offsets.begin(), offsets.end(), [](auto a, auto b) {
    return a.first * a.first + a.second * a.second < b.first * b.first + b.second * b.second;
  });
  for (const auto& [ox, oy] : offsets) {
    PatchBlock(previous_, x0 - ox, y0 - oy, r, &past);
    const uint32_t sad = SadBounded(cur.data(), past.data(), static_cast<int>(cur.size()), best);
    if (sad < best) {
      best = sad;
      *dx = ox;
      *dy = oy;
    }
  }
}

VisualOdometryResult VisualOdometry::Process(const cv::Mat& gray) {
  if (gray.type() != CV_8U || gray.cols != params_.image_width_px ||
      gray.rows != params_.image_height_px) {
    throw std::invalid_argument("visual odometry needs an 8-bit gray image of the odometry size");
  }
  VisualOdometryResult res;
  if (!previous_.empty()) {
    Track(gray, params_.patch_a_center_x, params_.patch_a_center_y, &res.patch_a_dx_px,
          &res.patch_a_dy_px);
    Track(gray, params_.patch_b_center_x, params_.patch_b_center_y, &res.patch_b_dx_px,
          &res.patch_b_dy_px);
    res.odometry.rotation_rad = params_.yaw_gain_deg_per_px * kDegToRad * res.patch_a_dx_px;
    res.odometry.translation_m = params_.speed_gain_m_per_px * res.patch_b_dy_px;
    res.valid = true;
  }
  previous_ = gray.clone();
  return res;
}

void VisualOdometry::Save(BinaryWriter& w) const {
  w.Tag("VO01");
  w.Write<uint8_t>(previous_.empty() ? 0 : 1);
  if (!previous_.empty()) w.WriteVector(std::vector<uint8_t>(previous_.datastart, previous_.dataend));
}

void VisualOdometry::Load(BinaryReader& r) {
  r.ExpectTag("VO01");
  previous_ = cv::Mat();
  if (r.Read<uint8_t>() == 0) return;
  std::vector<uint8_t> pixels = r.ReadVector<uint8_t>();
  if (pixels.size() != static_cast<size_t>(params_.image_width_px) * params_.image_height_px) {
    throw std::runtime_error("map state corrupt: odometry frame size");
  }
  previous_ = cv::Mat(params_.image_height_px, params_.image_width_px, CV_8U, pixels.data()).clone();
}

}  // namespace ratslam
