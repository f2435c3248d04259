#include "ratslam/sad.h"

#include <cstdlib>
#include <string_view>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define RATSLAM_X86 1
#endif

namespace ratslam {
namespace {

uint32_t SadBoundedScalar(const uint8_t* a, const uint8_t* b, int n_bytes, uint32_t bound) {
  uint32_t sum = 0;
  for (int chunk = 0; chunk < n_bytes; chunk += kSadChunkBytes) {
    for (int i = chunk; i < chunk + kSadChunkBytes; ++i) {
      sum += static_cast<uint32_t>(std::abs(int{a[i]} - int{b[i]}));
    }
    if (sum >= bound) return sum;
  }
  return sum;
}

#ifdef RATSLAM_X86
uint32_t SadBoundedSse2(const uint8_t* a, const uint8_t* b, int n_bytes, uint32_t bound) {
  __m128i acc = _mm_setzero_si128();
  for (int chunk = 0; chunk < n_bytes; chunk += kSadChunkBytes) {
    for (int i = chunk; i < chunk + kSadChunkBytes; i += 16) {
      const __m128i va = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a + i));
      const __m128i vb = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b + i));
      acc = _mm_add_epi64(acc, _mm_sad_epu8(va, vb));
    }
    const uint32_t sum =
        static_cast<uint32_t>(_mm_cvtsi128_si32(acc) + _mm_cvtsi128_si32(_mm_srli_si128(acc, 8)));
    if (sum >= bound) return sum;
  }
  return static_cast<uint32_t>(_mm_cvtsi128_si32(acc) + _mm_cvtsi128_si32(_mm_srli_si128(acc, 8)));
}

__attribute__((target("avx2"))) inline uint32_t HorizontalSum(__m256i v) {
  const __m128i s = _mm_add_epi64(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
  return static_cast<uint32_t>(_mm_cvtsi128_si32(s) + _mm_cvtsi128_si32(_mm_srli_si128(s, 8)));
}

__attribute__((target("avx2"))) uint32_t SadBoundedAvx2(const uint8_t* a, const uint8_t* b,
                                                         int n_bytes, uint32_t bound) {
  __m256i acc = _mm256_setzero_si256();
  for (int chunk = 0; chunk < n_bytes; chunk += kSadChunkBytes) {
    const __m256i a0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(a + chunk));
    const __m256i b0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b + chunk));
    const __m256i a1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(a + chunk + 32));
    const __m256i b1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b + chunk + 32));
    acc = _mm256_add_epi64(acc, _mm256_add_epi64(_mm256_sad_epu8(a0, b0), _mm256_sad_epu8(a1, b1)));
    // Checking the bound costs a horizontal add: do it every other chunk.
    if ((chunk / kSadChunkBytes) & 1) {
      const uint32_t sum = HorizontalSum(acc);
      if (sum >= bound) return sum;
    }
  }
  return HorizontalSum(acc);
}

__attribute__((target("avx2"))) inline __m256i Load32(const uint8_t* p) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}

__attribute__((target("avx2"))) uint32_t MinSadAvx2(const uint8_t* blocks, const int* order,
                                                     int n_order, const uint8_t* centre,
                                                     int n_bytes, uint32_t bound, int* best) {
  // The first 128 bytes (64 when that is the whole block) are summed for every block before the
  // first bound check; in template matching most shifts stop there. Partial sums only grow, so
  // when and how often the bound is checked cannot change which blocks end below it.
  const bool two = n_bytes >= 2 * kSadChunkBytes;
  const __m256i c0 = Load32(centre), c1 = Load32(centre + 32);
  const __m256i c2 = two ? Load32(centre + 64) : _mm256_setzero_si256();
  const __m256i c3 = two ? Load32(centre + 96) : _mm256_setzero_si256();
  const int head = two ? 2 * kSadChunkBytes : kSadChunkBytes;
  for (int i = 0; i < n_order; ++i) {
    const uint8_t* b = blocks + static_cast<size_t>(order[i]) * n_bytes;
    __m256i acc = _mm256_add_epi64(_mm256_sad_epu8(Load32(b), c0), _mm256_sad_epu8(Load32(b + 32), c1));
    if (two) {
      acc = _mm256_add_epi64(acc, _mm256_add_epi64(_mm256_sad_epu8(Load32(b + 64), c2),
                                                   _mm256_sad_epu8(Load32(b + 96), c3)));
    }
    uint32_t sum = HorizontalSum(acc);
    if (sum >= bound) continue;
    for (int chunk = head; chunk < n_bytes; chunk += kSadChunkBytes) {
      acc = _mm256_add_epi64(
          acc, _mm256_add_epi64(_mm256_sad_epu8(Load32(b + chunk), Load32(centre + chunk)),
                                _mm256_sad_epu8(Load32(b + chunk + 32), Load32(centre + chunk + 32))));
      if (((chunk - head) / kSadChunkBytes) & 1) {
        sum = HorizontalSum(acc);
        if (sum >= bound) break;
      }
    }
    sum = HorizontalSum(acc);
    if (sum < bound) {
      bound = sum;
      *best = order[i];
    }
  }
  return bound;
}
#endif

using SadFn = uint32_t (*)(const uint8_t*, const uint8_t*, int, uint32_t);

using MinSadFn = uint32_t (*)(const uint8_t*, const int*, int, const uint8_t*, int, uint32_t,
                              int*);

struct Kernel {
  SadFn fn;
  const char* name;
  MinSadFn min_fn;  // null: MinSadBounded loops over fn
};

Kernel ChooseKernel() {
  // RATSLAM_SAD_KERNEL=scalar|sse2 forces a slower kernel (tests and benchmarks compare them).
  const char* forced = std::getenv("RATSLAM_SAD_KERNEL");
  const std::string_view want = forced ? forced : "";
#ifdef RATSLAM_X86
  if (want != "scalar" && want != "sse2" && __builtin_cpu_supports("avx2")) {
    return {SadBoundedAvx2, "avx2", MinSadAvx2};
  }
  if (want != "scalar") return {SadBoundedSse2, "sse2", nullptr};
#endif
  return {SadBoundedScalar, "scalar", nullptr};
}

const Kernel& ActiveKernel() {
  static const Kernel kernel = ChooseKernel();
  return kernel;
}

}  // namespace

uint32_t SadBounded(const uint8_t* a, const uint8_t* b, int n_bytes, uint32_t bound) {
  return ActiveKernel().fn(a, b, n_bytes, bound);
}

uint32_t MinSadBounded(const uint8_t* blocks, const int* order, int n_order, const uint8_t* centre,
                       int n_bytes, uint32_t bound, int* best) {
  const Kernel& k = ActiveKernel();
  if (k.min_fn) return k.min_fn(blocks, order, n_order, centre, n_bytes, bound, best);
  for (int i = 0; i < n_order; ++i) {
    const uint32_t s =
        k.fn(blocks + static_cast<size_t>(order[i]) * n_bytes, centre, n_bytes, bound);
    if (s < bound) {
      bound = s;
      *best = order[i];
    }
  }
  return bound;
}

uint32_t SadScalar(const uint8_t* a, const uint8_t* b, int n_bytes) {
  return SadBoundedScalar(a, b, n_bytes, UINT32_MAX);
}

const char* SadKernelName() { return ActiveKernel().name; }

}  // namespace ratslam
