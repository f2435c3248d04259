#include "ratslam/visual_odometry.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "ratslam/angles.h"
#include "ratslam/sad.h"

#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace ratslam {
namespace {

constexpr double kDegToRad = kPi / 180.0;

// Copies the r x r window at (x0, y0) of image, normalised to 50 % mean, into the first r * r
// bytes of a padded block (padding stays 0). Tracking does this 2 x (2 rho + 1)^2 times per
// frame, so it is done here instead of by NormaliseMean() on a copy (whose OpenCV calls cost
// more than the arithmetic), with the same arithmetic and so the same bytes: cv::mean is the
// exact integer sum times 1.0 / n, and convertTo(CV_8U, alpha) multiplies each pixel in float by
// float(alpha), rounds to nearest even and saturates. (Checked against NormaliseMean on windows
// of many sizes and intensity ranges: identical.)
void PatchBlock(const cv::Mat& image, int x0, int y0, int r, uint8_t* block) {
  uint64_t sum = 0;
  for (int y = 0; y < r; ++y) {
    const uint8_t* in = image.ptr<uint8_t>(y0 + y) + x0;
    for (int x = 0; x < r; ++x) sum += in[x];
  }
  const double mean = static_cast<double>(sum) * (1.0 / (r * r));
  if (mean < 1e-9) {
    std::fill(block, block + r * r, uint8_t{128});
    return;
  }
  const float alpha = static_cast<float>(127.5 / mean);
  for (int y = 0; y < r; ++y) {
    const uint8_t* in = image.ptr<uint8_t>(y0 + y) + x0;
    uint8_t* out = block + y * r;
    int x = 0;
#ifdef __SSE2__
    const __m128 va = _mm_set1_ps(alpha);
    const __m128i zero = _mm_setzero_si128();
    auto scale4 = [&](__m128i u16, bool high) {
      const __m128i u32 = high ? _mm_unpackhi_epi16(u16, zero) : _mm_unpacklo_epi16(u16, zero);
      return _mm_cvtps_epi32(_mm_mul_ps(_mm_cvtepi32_ps(u32), va));  // rounds to nearest even
    };
    for (; x + 16 <= r; x += 16) {
      const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + x));
      const __m128i lo = _mm_unpacklo_epi8(v, zero), hi = _mm_unpackhi_epi8(v, zero);
      const __m128i a = _mm_packs_epi32(scale4(lo, false), scale4(lo, true));
      const __m128i b = _mm_packs_epi32(scale4(hi, false), scale4(hi, true));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x), _mm_packus_epi16(a, b));
    }
#endif
    for (; x < r; ++x) {
      const long v = std::lrintf(static_cast<float>(in[x]) * alpha);
      out[x] = static_cast<uint8_t>(std::clamp(v, 0L, 255L));
    }
  }
}

}  // namespace

VisualOdometry::VisualOdometry(const VisualOdometryParams& params) : params_(params) {
  // Offsets are visited by growing |d| so ties go to the smallest motion.
  const int rho = params_.offset_range_px;
  for (int oy = -rho; oy <= rho; ++oy)
    for (int ox = -rho; ox <= rho; ++ox) offsets_.emplace_back(ox, oy);
  std::stable_sort(offsets_.begin(), offsets_.end(), [](auto a, auto b) {
    return a.first * a.first + a.second * a.second < b.first * b.first + b.second * b.second;
  });
}

double PatchTexture(const cv::Mat& gray, int x0, int y0, int r, bool along_x) {
  uint64_t sum = 0, diff = 0;
  for (int y = 0; y < r; ++y) {
    const uint8_t* row = gray.ptr<uint8_t>(y0 + y) + x0;
    const uint8_t* below = y + 1 < r ? gray.ptr<uint8_t>(y0 + y + 1) + x0 : nullptr;
    for (int x = 0; x < r; ++x) {
      sum += row[x];
      if (along_x && x + 1 < r) diff += static_cast<uint64_t>(std::abs(int{row[x + 1]} - int{row[x]}));
      if (!along_x && below) diff += static_cast<uint64_t>(std::abs(int{below[x]} - int{row[x]}));
    }
  }
  if (sum == 0 || r < 2) return 0.0;
  const double pairs = static_cast<double>(r) * (r - 1);
  const double mean = static_cast<double>(sum) / (static_cast<double>(r) * r);
  return static_cast<double>(diff) / pairs / mean;
}

void VisualOdometry::PatchCorner(double cx, double cy, int* x0, int* y0) const {
  const int r = params_.patch_size_px;
  const int rho = params_.offset_range_px;
  const int w = params_.image_width_px, h = params_.image_height_px;
  *x0 = std::clamp(static_cast<int>(std::lround(cx * w)) - r / 2, rho, w - r - rho);
  *y0 = std::clamp(static_cast<int>(std::lround(cy * h)) - r / 2, rho, h - r - rho);
}

void VisualOdometry::Track(const cv::Mat& current, int x0, int y0, int* dx, int* dy) const {
  const int r = params_.patch_size_px;
  const int bytes = PaddedBlockBytes(r * r);
  std::vector<uint8_t> cur(bytes, 0), past(bytes, 0);
  PatchBlock(current, x0, y0, r, cur.data());
  uint32_t best = UINT32_MAX;
  *dx = 0;
  *dy = 0;
  // current(x) ~ previous(x - d): compare the current patch with the previous frame at -d.
  for (const auto& [ox, oy] : offsets_) {
    PatchBlock(previous_, x0 - ox, y0 - oy, r, past.data());
    const uint32_t sad = SadBounded(cur.data(), past.data(), bytes, best);
    if (sad < best) {
      best = sad;
      *dx = ox;
      *dy = oy;
    }
  }
}

namespace {
void CheckOdometryImage(const cv::Mat& gray, const VisualOdometryParams& p) {
  if (gray.type() != CV_8U || gray.cols != p.image_width_px || gray.rows != p.image_height_px) {
    throw std::invalid_argument("visual odometry needs an 8-bit gray image of the odometry size");
  }
}
}  // namespace

void VisualOdometry::Observe(const cv::Mat& gray) {
  CheckOdometryImage(gray, params_);
  previous_ = gray.clone();
}

VisualOdometryResult VisualOdometry::Process(const cv::Mat& gray) {
  CheckOdometryImage(gray, params_);
  VisualOdometryResult res;
  if (!previous_.empty()) {
    const int r = params_.patch_size_px;
    int ax = 0, ay = 0, bx = 0, by = 0;
    PatchCorner(params_.patch_a_center_x, params_.patch_a_center_y, &ax, &ay);
    PatchCorner(params_.patch_b_center_x, params_.patch_b_center_y, &bx, &by);
    res.patch_a_texture = PatchTexture(gray, ax, ay, r, true);
    res.patch_b_texture = PatchTexture(gray, bx, by, r, false);
    res.patch_a_flat = res.patch_a_texture < params_.min_patch_texture;
    res.patch_b_flat = res.patch_b_texture < params_.min_patch_texture;
    if (!res.patch_a_flat) {
      Track(gray, ax, ay, &res.patch_a_dx_px, &res.patch_a_dy_px);
      res.odometry.rotation_rad = params_.yaw_gain_deg_per_px * kDegToRad * res.patch_a_dx_px;
      last_textured_.rotation_rad = res.odometry.rotation_rad;
    } else if (params_.hold_motion_when_flat) {
      res.odometry.rotation_rad = last_textured_.rotation_rad;
    }
    if (!res.patch_b_flat) {
      Track(gray, bx, by, &res.patch_b_dx_px, &res.patch_b_dy_px);
      res.odometry.translation_m = params_.speed_gain_m_per_px * res.patch_b_dy_px;
      last_textured_.translation_m = res.odometry.translation_m;
    } else if (params_.hold_motion_when_flat) {
      res.odometry.translation_m = last_textured_.translation_m;
    }
    res.valid = true;
  }
  previous_ = gray.clone();
  return res;
}

void VisualOdometry::Save(BinaryWriter& w) const {
  w.Tag("VO02");
  w.Write(last_textured_.translation_m);
  w.Write(last_textured_.rotation_rad);
  w.Write<uint8_t>(previous_.empty() ? 0 : 1);
  if (!previous_.empty()) w.WriteVector(std::vector<uint8_t>(previous_.datastart, previous_.dataend));
}

void VisualOdometry::Load(BinaryReader& r) {
  r.ExpectTag("VO02");
  last_textured_.translation_m = r.Read<double>();
  last_textured_.rotation_rad = r.Read<double>();
  previous_ = cv::Mat();
  if (r.Read<uint8_t>() == 0) return;
  std::vector<uint8_t> pixels = r.ReadVector<uint8_t>();
  if (pixels.size() != static_cast<size_t>(params_.image_width_px) * params_.image_height_px) {
    throw std::runtime_error("map state corrupt: odometry frame size");
  }
  previous_ = cv::Mat(params_.image_height_px, params_.image_width_px, CV_8U, pixels.data()).clone();
}

}  // namespace ratslam
