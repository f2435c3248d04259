#include "ratslam/image.h"

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace ratslam {

cv::Mat ToGray(const cv::Mat& image, int width, int height) {
  if (image.empty()) throw std::invalid_argument("empty image");
  if (image.depth() != CV_8U) {
    throw std::invalid_argument("unsupported image depth (need 8-bit), type " +
                                std::to_string(image.type()));
  }
  cv::Mat gray;
  switch (image.channels()) {
    case 1: gray = image; break;
    case 3: cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY); break;
    case 4: cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY); break;
    default:
      throw std::invalid_argument("unsupported channel count " + std::to_string(image.channels()));
  }
  if (gray.cols == width && gray.rows == height) return gray.clone();
  cv::Mat out;
  cv::resize(gray, out, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  return out;
}

cv::Mat NormaliseMean(const cv::Mat& gray) {
  CV_Assert(gray.type() == CV_8U);
  const double mean = cv::mean(gray)[0];
  cv::Mat out;
  if (mean < 1e-9) {
    out = cv::Mat(gray.size(), CV_8U, cv::Scalar(128));
  } else {
    gray.convertTo(out, CV_8U, 127.5 / mean);  // rounds and saturates
  }
  return out;
}

double Contrast(const cv::Mat& gray) {
  cv::Scalar mean, stddev;
  cv::meanStdDev(gray, mean, stddev);
  return stddev[0] / 255.0;
}

namespace {

// OpenCV's 8-bit Gaussian kernel for ksize >= 9 taps and sigma 0: the sampled Gaussian of sigma
// 0.3 ((ksize - 1) / 2 - 1) + 0.8, scaled to 8 fractional bits with the rounding error carried
// from the outer taps inwards, the centre tap taking what is left of 256. half[t] is tap t from
// the centre (half[0] the centre).
std::vector<int> FixedGaussianHalfKernel(int ksize) {
  const int r = ksize / 2;
  const double sigma = (r - 1) * 0.3 + 0.8;
  std::vector<double> g(ksize);
  double total = 0;
  for (int i = 0; i < ksize; ++i) {
    const double x = i - r;
    g[i] = std::exp(-x * x / (2 * sigma * sigma));
    total += g[i];
  }
  std::vector<int> half(r + 1);
  double carry = 0;
  int outer = 0;
  for (int i = 0; i < r; ++i) {
    const double v = g[i] / total * 256 + carry;
    const int q = static_cast<int>(std::nearbyint(v));
    carry = v - q;
    half[r - i] = q;
    outer += 2 * q;
  }
  half[0] = 256 - outer;
  return half;
}

// BORDER_REFLECT index (fedcba|abcdefgh|hgfedcb) for |overhang| <= n.
int Reflect(int i, int n) { return i < 0 ? -i - 1 : (i >= n ? 2 * n - i - 1 : i); }

#if defined(__x86_64__) || defined(__i386__)
// Radii with a compiled blur (ksize 9 - 25); others go to OpenCV.
constexpr int kMinBlurRadius = 4, kMaxBlurRadius = 12;

__attribute__((target("avx2"))) inline __m256i Load32(const uint8_t* p) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}

// Symmetric 1-D convolution of 32 pixels, sum_t k_t (a(-t) + a(+t)), as two vectors of 16-bit
// sums in unpack order (pixels 0-7 and 16-23 in *lo, 8-15 and 24-31 in *hi), which packus puts
// back in order. at(t) is the 32 bytes of tap t. pair[t] holds (k_t, k_t) byte pairs, pair[0]
// (k_0, 0).
template <int R, class At>
__attribute__((target("avx2"), always_inline)) inline void Convolve32(const At& at,
                                                                    const __m256i* pair,
                                                                    __m256i* lo, __m256i* hi) {
  const __m256i zero = _mm256_setzero_si256();
  const __m256i c = at(0);
  __m256i a_lo = _mm256_maddubs_epi16(_mm256_unpacklo_epi8(c, zero), pair[0]);
  __m256i a_hi = _mm256_maddubs_epi16(_mm256_unpackhi_epi8(c, zero), pair[0]);
  for (int t = 1; t <= R; ++t) {
    const __m256i a = at(-t), b = at(t);
    a_lo = _mm256_add_epi16(a_lo, _mm256_maddubs_epi16(_mm256_unpacklo_epi8(a, b), pair[t]));
    a_hi = _mm256_add_epi16(a_hi, _mm256_maddubs_epi16(_mm256_unpackhi_epi8(a, b), pair[t]));
  }
  *lo = a_lo;
  *hi = a_hi;
}

// Taps of one column pass: rows[t] + x, rows centred on the output row.
struct ColumnTaps {
  const uint8_t* const* rows;
  int x;
  __attribute__((target("avx2"), always_inline)) __m256i operator()(int t) const {
    return Load32(rows[t] + x);
  }
};

// Taps of one row pass: p + t.
struct RowTaps {
  const uint8_t* p;
  __attribute__((target("avx2"), always_inline)) __m256i operator()(int t) const {
    return Load32(p + t);
  }
};

// Separable blur in integers: column pass R = sum_t k_t src(y + t) <= 255 * 256 (16 bits), kept as
// its high and low bytes h, l; row pass T = sum_t k_t R(x + t) = 256 H + L with H = sum k h and
// L = sum k l, each < 2^16. OpenCV's result (T + 2^15) >> 16 is then (H + 128 + (L >> 8)) >> 8
// (floor division distributes over the exact low part). Symmetric taps are paired so one
// maddubs (u8 x s8 pairs) does k_t (a + b); every tap is <= 64, so no pair saturates.
// R is the radius, a template argument so that the tap loops unroll and the taps stay in
// registers.
template <int R>
__attribute__((target("avx2"))) void BlurAvx2(const cv::Mat& src, const std::vector<int>& k,
                                              cv::Mat& dst) {
  constexpr int r = R;
  const int rows = src.rows, cols = src.cols, pitch = cols + 2 * r;
  // Every byte is written before it is read: no initialisation.
  std::unique_ptr<uint8_t[]> hi_plane(new uint8_t[static_cast<size_t>(rows) * pitch]);
  std::unique_ptr<uint8_t[]> lo_plane(new uint8_t[static_cast<size_t>(rows) * pitch]);
  const __m256i low_byte = _mm256_set1_epi16(0xFF), half = _mm256_set1_epi16(128);
  __m256i pair[R + 1];
  pair[0] = _mm256_set1_epi16(static_cast<int16_t>(k[0]));
  for (int t = 1; t <= r; ++t) pair[t] = _mm256_set1_epi16(static_cast<int16_t>(k[t] * 257));
  // Vectors of 32 pixels; the last one ends at the right edge and overlaps the one before it
  // (same values written twice), so only images narrower than 32 pixels take the scalar loops.
  const int vec_end = cols >= 32 ? cols : 0;
  auto vector_x = [cols](int x) { return std::min(x, cols - 32); };
  const uint8_t* row[2 * R + 1];
  for (int y = 0; y < rows; ++y) {
    for (int t = -r; t <= r; ++t) row[t + r] = src.ptr<uint8_t>(Reflect(y + t, rows));
    uint8_t* h = hi_plane.get() + static_cast<size_t>(y) * pitch + r;
    uint8_t* l = lo_plane.get() + static_cast<size_t>(y) * pitch + r;
    for (int x0 = 0; x0 < vec_end; x0 += 32) {
      const int x = vector_x(x0);
      __m256i s_lo, s_hi;
      Convolve32<R>(ColumnTaps{row + r, x}, pair, &s_lo, &s_hi);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(h + x),
                          _mm256_packus_epi16(_mm256_srli_epi16(s_lo, 8), _mm256_srli_epi16(s_hi, 8)));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(l + x),
                          _mm256_packus_epi16(_mm256_and_si256(s_lo, low_byte),
                                              _mm256_and_si256(s_hi, low_byte)));
    }
    for (int x = vec_end; x < cols; ++x) {
      int sum = k[0] * row[r][x];
      for (int t = 1; t <= r; ++t) sum += k[t] * (row[r - t][x] + row[r + t][x]);
      h[x] = static_cast<uint8_t>(sum >> 8);
      l[x] = static_cast<uint8_t>(sum & 0xFF);
    }
    for (int i = 0; i < r; ++i) {  // reflected margins for the row pass
      h[-1 - i] = h[i], l[-1 - i] = l[i];
      h[cols + i] = h[cols - 1 - i], l[cols + i] = l[cols - 1 - i];
    }
  }
  dst.create(rows, cols, CV_8U);
  // The row pass reads r bytes either side of its 32 pixels: inside the margins.
  for (int y = 0; y < rows; ++y) {
    const uint8_t* h = hi_plane.get() + static_cast<size_t>(y) * pitch + r;
    const uint8_t* l = lo_plane.get() + static_cast<size_t>(y) * pitch + r;
    uint8_t* out = dst.ptr<uint8_t>(y);
    for (int x0 = 0; x0 < vec_end; x0 += 32) {
      const int x = vector_x(x0);
      __m256i h_lo, h_hi, l_lo, l_hi;
      Convolve32<R>(RowTaps{h + x}, pair, &h_lo, &h_hi);
      Convolve32<R>(RowTaps{l + x}, pair, &l_lo, &l_hi);
      const __m256i v_lo = _mm256_srli_epi16(
          _mm256_adds_epu16(_mm256_add_epi16(h_lo, half), _mm256_srli_epi16(l_lo, 8)), 8);
      const __m256i v_hi = _mm256_srli_epi16(
          _mm256_adds_epu16(_mm256_add_epi16(h_hi, half), _mm256_srli_epi16(l_hi, 8)), 8);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + x), _mm256_packus_epi16(v_lo, v_hi));
    }
    for (int x = vec_end; x < cols; ++x) {
      int hs = k[0] * h[x], ls = k[0] * l[x];
      for (int t = 1; t <= r; ++t) {
        hs += k[t] * (h[x - t] + h[x + t]);
        ls += k[t] * (l[x - t] + l[x + t]);
      }
      out[x] = static_cast<uint8_t>(std::min(255, (hs + 128 + (ls >> 8)) >> 8));
    }
  }
}
#endif

// One output pixel's share of the source along one axis, as OpenCV's area resize computes it:
// source indices first .. first + weights.size() - 1 with float weights.
struct AreaSpan {
  int first = 0;
  std::vector<float> weights;
};

std::vector<AreaSpan> AreaSpans(int src_size, int dst_size) {
  const double scale = 1.0 / (static_cast<double>(dst_size) / src_size);
  std::vector<AreaSpan> spans(dst_size);
  for (int d = 0; d < dst_size; ++d) {
    const double f1 = d * scale, f2 = f1 + scale;
    const double cell = std::min(scale, src_size - f1);
    int s2 = static_cast<int>(std::floor(f2));
    s2 = std::min(s2, src_size - 1);
    const int s1 = std::min(static_cast<int>(std::ceil(f1)), s2);
    AreaSpan& span = spans[d];
    span.first = s1;
    if (s1 - f1 > 1e-3) {
      span.first = s1 - 1;
      span.weights.push_back(static_cast<float>((s1 - f1) / cell));
    }
    for (int s = s1; s < s2; ++s) span.weights.push_back(static_cast<float>(1.0 / cell));
    if (f2 - s2 > 1e-3) {
      span.weights.push_back(static_cast<float>(std::min(std::min(f2 - s2, 1.0), cell) / cell));
    }
  }
  return spans;
}


// Both axes' AreaSpans for a source and destination size, computed once per thread: a frame
// stream reduces every frame from the same size.
struct AreaTable {
  std::vector<AreaSpan> xs, ys;
};

const AreaTable& CachedAreaTable(cv::Size src, cv::Size dst) {
  thread_local std::map<std::array<int, 4>, AreaTable> cache;
  const std::array<int, 4> key{src.width, src.height, dst.width, dst.height};
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  if (cache.size() >= 16) cache.clear();
  AreaTable t{AreaSpans(src.width, dst.width), AreaSpans(src.height, dst.height)};
  return cache.emplace(key, std::move(t)).first->second;
}

// Rows of the area resize's row pass: row[y * width + dx] = sum_i src(y, first + i) * weight_i,
// added left to right from 0 as OpenCV does.
void AreaRowsScalar(const cv::Mat& src, const std::vector<AreaSpan>& xs, float* out) {
  const int width = static_cast<int>(xs.size());
  for (int y = 0; y < src.rows; ++y) {
    const uint8_t* in = src.ptr<uint8_t>(y);
    for (int dx = 0; dx < width; ++dx) {
      const uint8_t* p = in + xs[dx].first;
      float acc = 0;
      for (size_t i = 0; i < xs[dx].weights.size(); ++i) acc += p[i] * xs[dx].weights[i];
      out[static_cast<size_t>(y) * width + dx] = acc;
    }
  }
}

#if defined(__x86_64__) || defined(__i386__)
// The same sums for 8 rows at once: the rows are converted to float and transposed (one vector
// per source column holds 8 rows), then every output column is the same chain of multiplies and
// adds as in AreaRowsScalar, lane by lane. No FMA (the target has none), so each step rounds as
// the scalar code does.
__attribute__((target("avx2"))) void AreaRowsAvx2(const cv::Mat& src,
                                                  const std::vector<AreaSpan>& xs, float* out) {
  const int width = static_cast<int>(xs.size()), cols = src.cols;
  std::vector<float> columns(static_cast<size_t>(cols) * 8);  // column x at 8 x
  float* column = columns.data();
  const int vec_end = cols / 8 * 8;
  for (int y0 = 0; y0 < src.rows; y0 += 8) {
    const uint8_t* in[8];
    for (int i = 0; i < 8; ++i) in[i] = src.ptr<uint8_t>(std::min(y0 + i, src.rows - 1));
    for (int x = 0; x < vec_end; x += 8) {
      __m256 v[8];
      for (int i = 0; i < 8; ++i) {
        const __m128i bytes = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(in[i] + x));
        v[i] = _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(bytes));
      }
      // 8x8 transpose: v[i] holds row i's columns x..x+7; column[x + j] gets column j's rows.
      const __m256 t0 = _mm256_unpacklo_ps(v[0], v[1]), t1 = _mm256_unpackhi_ps(v[0], v[1]);
      const __m256 t2 = _mm256_unpacklo_ps(v[2], v[3]), t3 = _mm256_unpackhi_ps(v[2], v[3]);
      const __m256 t4 = _mm256_unpacklo_ps(v[4], v[5]), t5 = _mm256_unpackhi_ps(v[4], v[5]);
      const __m256 t6 = _mm256_unpacklo_ps(v[6], v[7]), t7 = _mm256_unpackhi_ps(v[6], v[7]);
      const __m256 u0 = _mm256_shuffle_ps(t0, t2, 0x44), u1 = _mm256_shuffle_ps(t0, t2, 0xEE);
      const __m256 u2 = _mm256_shuffle_ps(t1, t3, 0x44), u3 = _mm256_shuffle_ps(t1, t3, 0xEE);
      const __m256 u4 = _mm256_shuffle_ps(t4, t6, 0x44), u5 = _mm256_shuffle_ps(t4, t6, 0xEE);
      const __m256 u6 = _mm256_shuffle_ps(t5, t7, 0x44), u7 = _mm256_shuffle_ps(t5, t7, 0xEE);
      _mm256_storeu_ps(column + 8 * (x + 0), _mm256_permute2f128_ps(u0, u4, 0x20));
      _mm256_storeu_ps(column + 8 * (x + 1), _mm256_permute2f128_ps(u1, u5, 0x20));
      _mm256_storeu_ps(column + 8 * (x + 2), _mm256_permute2f128_ps(u2, u6, 0x20));
      _mm256_storeu_ps(column + 8 * (x + 3), _mm256_permute2f128_ps(u3, u7, 0x20));
      _mm256_storeu_ps(column + 8 * (x + 4), _mm256_permute2f128_ps(u0, u4, 0x31));
      _mm256_storeu_ps(column + 8 * (x + 5), _mm256_permute2f128_ps(u1, u5, 0x31));
      _mm256_storeu_ps(column + 8 * (x + 6), _mm256_permute2f128_ps(u2, u6, 0x31));
      _mm256_storeu_ps(column + 8 * (x + 7), _mm256_permute2f128_ps(u3, u7, 0x31));
    }
    for (int x = vec_end; x < cols; ++x) {
      for (int i = 0; i < 8; ++i) column[8 * x + i] = in[i][x];
    }
    const int lanes = std::min(8, src.rows - y0);
    alignas(32) float lane[8];
    for (int dx = 0; dx < width; ++dx) {
      const float* p = column + 8 * xs[dx].first;
      __m256 acc = _mm256_setzero_ps();
      for (size_t i = 0; i < xs[dx].weights.size(); ++i) {
        acc = _mm256_add_ps(acc, _mm256_mul_ps(_mm256_loadu_ps(p + 8 * i), _mm256_set1_ps(xs[dx].weights[i])));
      }
      _mm256_store_ps(lane, acc);
      for (int i = 0; i < lanes; ++i) out[static_cast<size_t>(y0 + i) * width + dx] = lane[i];
    }
  }
}
#endif

}  // namespace

cv::Mat GaussianBlurReflect(const cv::Mat& gray, int ksize) {
  CV_Assert(gray.type() == CV_8U && ksize >= 1 && ksize % 2 == 1);
  cv::Mat out;
#if defined(__x86_64__) || defined(__i386__)
  const int r = ksize / 2;
  if (r >= kMinBlurRadius && r <= kMaxBlurRadius && r <= gray.rows && r <= gray.cols &&
      __builtin_cpu_supports("avx2")) {
    const std::vector<int> k = FixedGaussianHalfKernel(ksize);
    if (k[0] <= 127 && *std::max_element(k.begin() + 1, k.end()) <= 64) {
      using Blur = void (*)(const cv::Mat&, const std::vector<int>&, cv::Mat&);
      static constexpr Blur kBlur[] = {BlurAvx2<4>,  BlurAvx2<5>,  BlurAvx2<6>,
                                       BlurAvx2<7>,  BlurAvx2<8>,  BlurAvx2<9>,
                                       BlurAvx2<10>, BlurAvx2<11>, BlurAvx2<12>};
      kBlur[r - kMinBlurRadius](gray, k, out);
      return out;
    }
  }
#endif
  cv::GaussianBlur(gray, out, cv::Size(ksize, ksize), 0, 0, cv::BORDER_REFLECT);
  return out;
}

cv::Mat ResizeArea(const cv::Mat& gray, cv::Size size) {
  CV_Assert(gray.type() == CV_8U && size.width > 0 && size.height > 0);
  const double scale_x = 1.0 / (static_cast<double>(size.width) / gray.cols);
  const double scale_y = 1.0 / (static_cast<double>(size.height) / gray.rows);
  const bool whole = std::abs(scale_x - std::lround(scale_x)) < DBL_EPSILON &&
                     std::abs(scale_y - std::lround(scale_y)) < DBL_EPSILON;
  cv::Mat out;
  if (scale_x < 1 || scale_y < 1 || whole) {
    cv::resize(gray, out, size, 0, 0, cv::INTER_AREA);
    return out;
  }
  const AreaTable& table = CachedAreaTable(gray.size(), size);
  const std::vector<AreaSpan>& xs = table.xs;
  const std::vector<AreaSpan>& ys = table.ys;
  // Row pass for every source row, then the column pass in OpenCV's order: each output row adds
  // its weighted row sums top to bottom.
  std::vector<float> rows(static_cast<size_t>(gray.rows) * size.width);
#if defined(__x86_64__) || defined(__i386__)
  if (__builtin_cpu_supports("avx2")) {
    AreaRowsAvx2(gray, xs, rows.data());
  } else {
    AreaRowsScalar(gray, xs, rows.data());
  }
#else
  AreaRowsScalar(gray, xs, rows.data());
#endif
  out.create(size, CV_8U);
  std::vector<float> sum(size.width);
  for (int dy = 0; dy < size.height; ++dy) {
    const AreaSpan& span_y = ys[dy];
    for (size_t j = 0; j < span_y.weights.size(); ++j) {
      const float* row = rows.data() + static_cast<size_t>(span_y.first + j) * size.width;
      const float beta = span_y.weights[j];
      for (int dx = 0; dx < size.width; ++dx) sum[dx] = j == 0 ? beta * row[dx] : sum[dx] + beta * row[dx];
    }
    uint8_t* o = out.ptr<uint8_t>(dy);
    for (int dx = 0; dx < size.width; ++dx) o[dx] = cv::saturate_cast<uint8_t>(sum[dx]);
  }
  return out;
}

}  // namespace ratslam
