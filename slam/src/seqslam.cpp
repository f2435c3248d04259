#include "ratslam/seqslam.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "ratslam/image.h"
#include "ratslam/sad.h"

namespace ratslam {
namespace {

// Patch-normalised values are stored as bytes 128 + kLevelsPerStd z: an 8x8 patch has
// |z| <= sqrt(63) < 8, so the scale 16 spans the byte range; rounding moves a mean absolute
// difference (about 1.1 std between unrelated images) by well under 1 %. Bytes make the
// difference column exact integers from the project's SAD kernel: a quarter of the memory of
// floats, SIMD, and the same on every CPU.
constexpr double kLevelsPerStd = 16.0;
constexpr uint8_t kZeroLevel = 128;

void Require(bool ok, const char* field, const std::string& problem) {
  if (!ok) throw std::invalid_argument(std::string("seqslam.") + field + " " + problem);
}

template <class T>
std::string Got(T v) {
  return ", got " + std::to_string(v);
}

void Validate(const SeqSlamParams& p) {
  // Upper limits keep every allocation bounded, the SAD (255 w h < 2^32) and the contrast
  // sums ((255 w h)^2 (2 contrast_window + 1) < 2^63) exact.
  Require(p.image_width_px >= 4 && p.image_width_px <= 256, "image_width_px",
          "must be in [4, 256]" + Got(p.image_width_px));
  Require(p.image_height_px >= 4 && p.image_height_px <= 256, "image_height_px",
          "must be in [4, 256]" + Got(p.image_height_px));
  Require(p.patch_size_px >= 2 && p.patch_size_px <= std::min(p.image_width_px, p.image_height_px),
          "patch_size_px", "must be in [2, min(image_width_px, image_height_px)]" + Got(p.patch_size_px));
  Require(p.sequence_length >= 1 && p.sequence_length <= 10000, "sequence_length",
          "must be in [1, 10000]" + Got(p.sequence_length));
  Require(std::isfinite(p.velocity_min) && p.velocity_min > 0 && p.velocity_min <= 100,
          "velocity_min", "must be in (0, 100]" + Got(p.velocity_min));
  Require(std::isfinite(p.velocity_max) && p.velocity_max >= p.velocity_min && p.velocity_max <= 100,
          "velocity_max", "must be in [velocity_min, 100]" + Got(p.velocity_max));
  Require(p.velocity_steps >= 1 && p.velocity_steps <= 1000, "velocity_steps",
          "must be in [1, 1000]" + Got(p.velocity_steps));
  Require(p.contrast_window >= 1 && p.contrast_window <= 1000, "contrast_window",
          "must be in [1, 1000]" + Got(p.contrast_window));
  Require(p.exclude_recent >= 0, "exclude_recent", "must be >= 0" + Got(p.exclude_recent));
  Require(std::isfinite(p.uniqueness_threshold) && p.uniqueness_threshold > 0 &&
              p.uniqueness_threshold <= 1,
          "uniqueness_threshold", "must be in (0, 1]" + Got(p.uniqueness_threshold));
  Require(p.uniqueness_window >= 0, "uniqueness_window", "must be >= 0" + Got(p.uniqueness_window));
}

}  // namespace

cv::Mat PatchNormalise(const cv::Mat& gray, int patch_size_px) {
  if (gray.empty() || gray.type() != CV_8UC1) {
    throw std::invalid_argument("PatchNormalise needs a non-empty 8-bit gray image");
  }
  if (patch_size_px < 1) throw std::invalid_argument("PatchNormalise: patch_size_px must be >= 1");
  cv::Mat out(gray.size(), CV_32F);
  for (int y0 = 0; y0 < gray.rows; y0 += patch_size_px) {
    const int y1 = std::min(gray.rows, y0 + patch_size_px);
    for (int x0 = 0; x0 < gray.cols; x0 += patch_size_px) {
      const int x1 = std::min(gray.cols, x0 + patch_size_px);
      // Integer sums: m var m = m S2 - S1^2 is exact, so a flat patch gives exactly 0 (no
      // rounding noise scaled up to unit std).
      int64_t s1 = 0, s2 = 0;
      for (int y = y0; y < y1; ++y) {
        const uint8_t* row = gray.ptr<uint8_t>(y);
        for (int x = x0; x < x1; ++x) {
          s1 += row[x];
          s2 += int64_t{row[x]} * row[x];
        }
      }
      const int64_t m = int64_t{y1 - y0} * (x1 - x0);
      const int64_t q = m * s2 - s1 * s1;
      // z = (x - S1/m) / (sqrt(q)/m) = (m x - S1) / sqrt(q)
      const double scale = q > 0 ? 1.0 / std::sqrt(static_cast<double>(q)) : 0.0;
      for (int y = y0; y < y1; ++y) {
        const uint8_t* row = gray.ptr<uint8_t>(y);
        float* o = out.ptr<float>(y);
        for (int x = x0; x < x1; ++x) {
          o[x] = static_cast<float>(static_cast<double>(m * row[x] - s1) * scale);
        }
      }
    }
  }
  return out;
}

SeqSlam::SeqSlam(const SeqSlamParams& params) : params_(params) {
  Validate(params_);
  block_bytes_ = PaddedBlockBytes(params_.image_width_px * params_.image_height_px);
  const int n = params_.velocity_steps;
  for (int i = 0; i < n; ++i) {
    const double v = n == 1 ? 0.5 * (params_.velocity_min + params_.velocity_max)
                            : params_.velocity_min +
                                  (params_.velocity_max - params_.velocity_min) * i / (n - 1);
    std::vector<int> off(static_cast<size_t>(params_.sequence_length));
    for (int k = 0; k < params_.sequence_length; ++k) off[k] = static_cast<int>(std::lround(v * k));
    // Two velocities that round to the same line would only repeat work.
    if (offsets_.empty() || offsets_.back() != off) offsets_.push_back(std::move(off));
  }
  columns_.resize(static_cast<size_t>(params_.sequence_length));
  frame_block_.assign(static_cast<size_t>(block_bytes_), kZeroLevel);
}

void SeqSlam::DifferenceColumn(const uint8_t* frame, int n, std::vector<float>* column) {
  sad_.resize(static_cast<size_t>(n));
  uint32_t lowest = UINT32_MAX;
  for (int j = 0; j < n; ++j) {
    sad_[j] = SadBounded(frame, templates_.data() + static_cast<size_t>(j) * block_bytes_,
                         block_bytes_, UINT32_MAX);
    lowest = std::min(lowest, sad_[j]);
  }
  // Local contrast enhancement (the paper's D-hat): z = (D - mean) / std over the templates
  // within +-W of j, from sliding sums of d = SAD - lowest: exact integers (d^2 (2W + 1) < 2^63
  // within the parameter limits), so there is no drift and a flat window has exactly var 0.
  // With m <= 2W + 1 values, |z| <= sqrt(m - 1) <= sqrt(2W) (Samuelson's inequality), so
  // z + sqrt(2W) >= 0: sequence sums stay positive and the ratio of two of them is meaningful.
  // A flat window gives the neutral sqrt(2W).
  const int w = params_.contrast_window;
  const double offset = std::sqrt(2.0 * w);
  column->resize(static_cast<size_t>(n));
  int64_t s1 = 0, s2 = 0;
  int lo = 0, hi = 0;  // window [lo, hi)
  for (int j = 0; j < n; ++j) {
    const int want_lo = std::max(0, j - w), want_hi = std::min(n, j + w + 1);
    for (; hi < want_hi; ++hi) {
      const int64_t d = sad_[hi] - lowest;
      s1 += d;
      s2 += d * d;
    }
    for (; lo < want_lo; ++lo) {
      const int64_t d = sad_[lo] - lowest;
      s1 -= d;
      s2 -= d * d;
    }
    const double m = hi - lo;
    const double mean = static_cast<double>(s1) / m;
    const double mean_square = static_cast<double>(s2) / m;
    const double var = mean_square - mean * mean;
    // Below 1e-12 of the mean square the difference is rounding of equal values: flat.
    const double z = var > 1e-12 * mean_square
                         ? (static_cast<double>(sad_[j] - lowest) - mean) / std::sqrt(var)
                         : 0.0;
    (*column)[j] = static_cast<float>(std::clamp(z + offset, 0.0, 2 * offset));
  }
}

SeqSlamMatch SeqSlam::Process(const cv::Mat& image) {
  const cv::Mat gray = ToGray(image, params_.image_width_px, params_.image_height_px);
  const cv::Mat z = PatchNormalise(gray, params_.patch_size_px);
  uint8_t* q = frame_block_.data();
  for (int y = 0; y < z.rows; ++y) {
    const float* row = z.ptr<float>(y);
    for (int x = 0; x < z.cols; ++x) {
      const long level = std::lround(kZeroLevel + kLevelsPerStd * row[x]);
      *q++ = static_cast<uint8_t>(std::clamp(level, 0L, 255L));
    }
  }

  const int t = templates();  // this frame's index and template id
  const int ds = params_.sequence_length;
  // Lines end before t - exclude_recent and reach column t - k at most k templates later, so
  // the last exclude_recent - ds + 1 templates are never looked up. They are left out of the
  // column, and so of its contrast statistics too: they are this pass's own recent views.
  const int length = std::clamp(t - params_.exclude_recent + ds - 1, 0, t);
  std::vector<float>& column = columns_[static_cast<size_t>(t % ds)];
  DifferenceColumn(frame_block_.data(), length, &column);

  SeqSlamMatch m;
  m.frame = t;
  if (t >= ds - 1) {
    // Candidates: templates of frames before t - exclude_recent.
    const int n_candidates = std::max(0, t - params_.exclude_recent);
    score_.assign(static_cast<size_t>(n_candidates), std::numeric_limits<float>::infinity());
    for (const std::vector<int>& off : offsets_) {
      // Every term of a line must exist: j - off[k] >= 0 (and below column t-k's length, which
      // the column length above guarantees; kept as a guard). A sum with terms skipped would be
      // smaller and favour the start of the map.
      const int lo = off.back();
      int hi = n_candidates;
      for (int k = 0; k < ds; ++k) {
        hi = std::min(hi, static_cast<int>(Column(t - k).size()) + off[k]);
      }
      if (lo >= hi) continue;
      sum_.assign(column.begin() + lo, column.begin() + hi);
      for (int k = 1; k < ds; ++k) {
        const float* c = Column(t - k).data() + lo - off[k];
        float* s = sum_.data();
        for (int i = 0, n = hi - lo; i < n; ++i) s[i] += c[i];
      }
      for (int i = 0, n = hi - lo; i < n; ++i) score_[lo + i] = std::min(score_[lo + i], sum_[i]);
    }
    int best = -1;
    for (int j = 0; j < n_candidates; ++j) {
      if (std::isfinite(score_[j]) && (best < 0 || score_[j] < score_[best])) best = j;
    }
    if (best >= 0) {
      m.best_id = best;
      m.score = score_[best];
      // The paper's uniqueness test, with one change for an online map: a template that recalled
      // place p stands for p, so the best template's place is excluded as well as its
      // neighbourhood. Otherwise, from the third lap on, laps 1 and 2 would be two equally good
      // matches of each place and neither would ever be unique.
      const int w = params_.uniqueness_window;
      const int best_place = place_[best];
      float second = std::numeric_limits<float>::infinity();
      int competitors = 0;
      for (int j = 0; j < n_candidates; ++j) {
        if (std::abs(j - best) > w && std::abs(place_[j] - best_place) > w &&
            std::isfinite(score_[j])) {
          second = std::min(second, score_[j]);
          ++competitors;
        }
      }
      // In a small map the best of the 2w + 1 templates around j* would face a handful of
      // competitors, and the best of few is biased high, the ratio low (a novel frame of the
      // tests was recalled so): the ratio needs at least as many competitors as the window
      // holds. 0 / 0 (two perfect matches) is NaN: not unique.
      if (competitors >= 2 * w + 1) m.ratio = m.score / second;
      m.matched = m.ratio < params_.uniqueness_threshold;
    }
  }

  m.new_place = !m.matched;
  m.place_id = m.matched ? place_[m.best_id] : t;
  templates_.insert(templates_.end(), frame_block_.begin(), frame_block_.end());
  place_.push_back(m.place_id);
  return m;
}

size_t SeqSlam::MemoryBytes() const {
  size_t bytes = templates_.capacity() + place_.capacity() * sizeof(int) +
                 sad_.capacity() * sizeof(uint32_t) + (sum_.capacity() + score_.capacity()) * sizeof(float) +
                 frame_block_.capacity() + columns_.capacity() * sizeof(std::vector<float>);
  for (const std::vector<float>& c : columns_) bytes += c.capacity() * sizeof(float);
  for (const std::vector<int>& o : offsets_) bytes += o.capacity() * sizeof(int);
  return bytes;
}

}  // namespace ratslam
