#include "ratslam/template_search.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "ratslam/sad.h"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define RATSLAM_X86 1
#endif

namespace ratslam {
namespace {

constexpr int kCells = 4;        // 2 x 2
constexpr int kFineCells = 16;   // 4 x 4
constexpr int kShiftLanes = 16;  // u16 lanes of one AVX2 vector

// Sums of the 2 x 2 cells of the s x s window with corner (x0, y0): cell (cx, cy) covers columns
// [x0 + cx * h, x0 + (cx ? s : h)) with h = s / 2, rows alike. At most 255 * 16^2 < 2^16 for
// s <= 32 (Match uses the cells only then).
void CellSums(const cv::Mat& image, int x0, int y0, int s, uint16_t* out) {
  const int h = s / 2;
  for (int cy = 0; cy < 2; ++cy) {
    for (int cx = 0; cx < 2; ++cx) {
      uint32_t sum = 0;
      for (int y = y0 + cy * h; y < y0 + (cy ? s : h); ++y) {
        const uint8_t* row = image.ptr<uint8_t>(y);
        for (int x = x0 + cx * h; x < x0 + (cx ? s : h); ++x) sum += row[x];
      }
      out[cy * 2 + cx] = static_cast<uint16_t>(sum);
    }
  }
}

// Sums of the g x g cells of the s x s window with corner (x0, y0): cell i covers [i * q, (i + 1) * q)
// with q = s / g, the last cell to s. g = 2: at most 255 * 16^2 < 2^16 for s <= 32; g = 4:
// 255 * 11^2 for s <= 32.
void GridSums(const cv::Mat& image, int x0, int y0, int s, int g, uint16_t* out) {
  const int q = s / g;
  for (int cy = 0; cy < g; ++cy) {
    for (int cx = 0; cx < g; ++cx) {
      uint32_t sum = 0;
      for (int y = y0 + cy * q; y < y0 + (cy == g - 1 ? s : (cy + 1) * q); ++y) {
        const uint8_t* row = image.ptr<uint8_t>(y);
        for (int x = x0 + cx * q; x < x0 + (cx == g - 1 ? s : (cx + 1) * q); ++x) sum += row[x];
      }
      out[cy * g + cx] = static_cast<uint16_t>(sum);
    }
  }
}

#ifdef RATSLAM_X86
// The 4 x 4 bound of one template: as LowerBoundsAvx2 with 16 cells.
__attribute__((target("avx2"))) uint32_t FineBoundAvx2(const uint16_t* frame_cells, int vectors,
                                                       const uint16_t* cells) {
  constexpr int kMaxVectors = 8;
  __m256i acc[kMaxVectors];
  for (int v = 0; v < kMaxVectors; ++v) acc[v] = _mm256_setzero_si256();
  for (int c = 0; c < kFineCells; ++c) {
    const __m256i t = _mm256_set1_epi16(static_cast<int16_t>(cells[c]));
    const uint16_t* row = frame_cells + c * vectors * kShiftLanes;
    for (int v = 0; v < vectors; ++v) {
      const __m256i f = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(row + v * kShiftLanes));
      acc[v] = _mm256_adds_epu16(acc[v], _mm256_or_si256(_mm256_subs_epu16(f, t), _mm256_subs_epu16(t, f)));
    }
  }
  __m256i m = acc[0];
  for (int v = 1; v < vectors; ++v) m = _mm256_min_epu16(m, acc[v]);
  const __m128i m2 = _mm_min_epu16(_mm256_castsi256_si128(m), _mm256_extracti128_si256(m, 1));
  return static_cast<uint32_t>(_mm_cvtsi128_si32(_mm_minpos_epu16(m2)) & 0xFFFF);
}

// Lower bounds of the SAD of every template against the frame: per template, the smallest over
// shifts of sum_c |F[c][shift] - C_j[c]|, with saturating 16-bit sums (a saturated sum is still
// <= the true one, so still a lower bound). frame_cells: kCells rows of `vectors` x 16 lanes,
// padded lanes 0xFFFF after saturation by `pad`.
__attribute__((target("avx2"))) void LowerBoundsAvx2(const uint16_t* frame_cells, int vectors,
                                                     const uint16_t* template_cells, int n,
                                                     uint32_t* out) {
  constexpr int kMaxVectors = 8;
  __m256i f[kCells][kMaxVectors];
  for (int c = 0; c < kCells; ++c) {
    for (int v = 0; v < vectors; ++v) {
      f[c][v] = _mm256_loadu_si256(
          reinterpret_cast<const __m256i*>(frame_cells + (c * vectors + v) * kShiftLanes));
    }
  }
  for (int j = 0; j < n; ++j) {
    __m256i acc[kMaxVectors];
    for (int v = 0; v < kMaxVectors; ++v) acc[v] = _mm256_setzero_si256();
    for (int c = 0; c < kCells; ++c) {
      const __m256i t = _mm256_set1_epi16(static_cast<int16_t>(template_cells[j * kCells + c]));
      for (int v = 0; v < vectors; ++v) {
        const __m256i d = _mm256_or_si256(_mm256_subs_epu16(f[c][v], t), _mm256_subs_epu16(t, f[c][v]));
        acc[v] = _mm256_adds_epu16(acc[v], d);
      }
    }
    __m256i m = acc[0];
    for (int v = 1; v < vectors; ++v) m = _mm256_min_epu16(m, acc[v]);
    const __m128i m2 = _mm_min_epu16(_mm256_castsi256_si128(m), _mm256_extracti128_si256(m, 1));
    out[j] = static_cast<uint32_t>(_mm_cvtsi128_si32(_mm_minpos_epu16(m2)) & 0xFFFF);
  }
}
#endif

}  // namespace

TemplateSearch::TemplateSearch(const ViewTemplateParams& params)
    : params_(params), block_bytes_(PaddedBlockBytes(params.subframe_px * params.subframe_px)) {
  const int n = 2 * params_.offset_range_px + 1;
  shifts_ = n * n;
  const int zero = params_.offset_range_px * n + params_.offset_range_px;
  shift_order_.push_back(zero);
  for (int k = 0; k < shifts_; ++k) {
    if (k != zero) shift_order_.push_back(k);
  }
}

void TemplateSearch::Sync(const ViewTemplates& vt) {
  const int s = params_.subframe_px, c = (params_.template_size_px - s) / 2;
  for (int id = size(); id < vt.size(); ++id) {
    const cv::Mat image = vt.image(id);
    cells_.resize(cells_.size() + kCells);
    CellSums(image, c, c, s, cells_.data() + cells_.size() - kCells);
    fine_cells_.resize(fine_cells_.size() + kFineCells);
    GridSums(image, c, c, s, 4, fine_cells_.data() + fine_cells_.size() - kFineCells);
  }
  size_ = vt.size();
}

size_t TemplateSearch::MemoryBytes() const {
  return (cells_.capacity() + fine_cells_.capacity()) * sizeof(uint16_t) +
         shift_order_.capacity() * sizeof(int);
}

TemplateMatch TemplateSearch::Match(const ViewTemplates& vt, const PreparedFrame& frame,
                                    double* best_ratio_out) const {
  if (vt.size() != size()) {
    throw std::logic_error("TemplateSearch::Match: the store has " + std::to_string(vt.size()) +
                           " templates, the index " + std::to_string(size()) + " (Sync first)");
  }
  const int n_templates = size();
  if (n_templates < kMinIndexedTemplates) {
    last_exact_ = n_templates;
    return vt.Match(frame, best_ratio_out);
  }
  const std::vector<double>& thresholds = vt.thresholds();
  const int s = params_.subframe_px, sigma = params_.offset_range_px;
  const int c = (params_.template_size_px - s) / 2, n = 2 * sigma + 1;
  const double norm = 255.0 * s * s;

  // Coarse level: lower bounds for every template (0 where they cannot be computed).
  std::vector<uint32_t> lower(n_templates, 0);
  const int vectors = (shifts_ + kShiftLanes - 1) / kShiftLanes;
  bool bounded = false;
  std::vector<uint16_t> fine(static_cast<size_t>(kFineCells) * vectors * kShiftLanes, 0);
#ifdef RATSLAM_X86
  if (s <= 32 && vectors <= 8 && __builtin_cpu_supports("avx2")) {
    std::vector<uint16_t> frame_cells(static_cast<size_t>(kCells) * vectors * kShiftLanes, 0xFFFF);
    for (int k = 0; k < shifts_; ++k) {
      const int dy = k / n - sigma, dx = k % n - sigma;
      uint16_t sums[kCells];
      CellSums(frame.image, c + dx, c + dy, s, sums);
      for (int cell = 0; cell < kCells; ++cell) frame_cells[cell * vectors * kShiftLanes + k] = sums[cell];
    }
    // Lanes past the last shift repeat the zero shift, so they cannot lower the minimum.
    for (int cell = 0; cell < kCells; ++cell) {
      uint16_t* row = frame_cells.data() + cell * vectors * kShiftLanes;
      std::fill(row + shifts_, row + vectors * kShiftLanes, row[shift_order_.front()]);
    }
    LowerBoundsAvx2(frame_cells.data(), vectors, cells_.data(), n_templates, lower.data());
    // The 4 x 4 cells, the same way (only used when s >= 4).
    for (int k = 0; k < shifts_; ++k) {
      const int dy = k / n - sigma, dx = k % n - sigma;
      uint16_t sums[kFineCells];
      GridSums(frame.image, c + dx, c + dy, s, 4, sums);
      for (int cell = 0; cell < kFineCells; ++cell) fine[cell * vectors * kShiftLanes + k] = sums[cell];
    }
    for (int cell = 0; cell < kFineCells; ++cell) {
      uint16_t* row = fine.data() + cell * vectors * kShiftLanes;
      std::fill(row + shifts_, row + vectors * kShiftLanes, row[shift_order_.front()]);
    }
    bounded = true;
  }
#endif

  TemplateMatch m;
  double best_ratio = std::numeric_limits<double>::infinity();
  int best_shift = shift_order_.front();
  last_exact_ = 0;
  auto visit = [&](int j) {
    const double limit = best_ratio * thresholds[j] * norm;
    // bound below is at most limit + 2: a template whose lower bound reaches that is cut by it.
    if (lower[j] >= limit + 2) return;
    const uint32_t bound =
        limit >= 4.0e9 ? UINT32_MAX : static_cast<uint32_t>(std::ceil(limit)) + 1;
    if (lower[j] >= bound) return;  // its SAD is >= bound: it cannot beat or tie the best
#ifdef RATSLAM_X86
    if (bounded && s >= 4 &&
        FineBoundAvx2(fine.data(), vectors, fine_cells_.data() + static_cast<size_t>(j) * kFineCells) >= bound) {
      return;
    }
#endif
    ++last_exact_;
    int shift = shift_order_.front();
    const uint32_t sad = MinSadBounded(frame.shifted.data(), shift_order_.data(), shifts_,
                                       vt.centre_block(j),
                                       block_bytes_, bound, &shift);
    if (sad >= bound) return;
    const double d = sad / norm;
    const double ratio = d / thresholds[j];
    // The in-order search keeps the first of equal ratios: the smallest id.
    if (ratio < best_ratio || (ratio == best_ratio && j < m.best_id)) {
      best_ratio = ratio;
      best_shift = shift;
      m.best_id = j;
      m.score = d;
      m.threshold = thresholds[j];
    }
  };
  // First the templates with the smallest bounds, smallest first: the match is usually among
  // them, and once it is found the bound cuts nearly all the rest. Then the others in id order.
  std::vector<char> seen;
  if (bounded && n_templates > 0) {
    constexpr int kSeeds = 128;
    std::vector<int> order(n_templates);
    for (int j = 0; j < n_templates; ++j) order[j] = j;
    const int seeds = std::min(kSeeds, n_templates);
    auto by_bound = [&](int a, int b) { return lower[a] < lower[b] || (lower[a] == lower[b] && a < b); };
    std::nth_element(order.begin(), order.begin() + (seeds - 1), order.end(), by_bound);
    std::sort(order.begin(), order.begin() + seeds, by_bound);
    seen.assign(n_templates, 0);
    for (int i = 0; i < seeds; ++i) {
      visit(order[i]);
      seen[order[i]] = 1;
    }
  }
  for (int j = 0; j < n_templates; ++j) {
    if (seen.empty() || !seen[j]) visit(j);
  }
  if (m.best_id >= 0) {
    m.shift_x_px = best_shift % n - sigma;
    m.shift_y_px = best_shift / n - sigma;
  }
  if (best_ratio_out) *best_ratio_out = best_ratio;
  return m;
}

}  // namespace ratslam
