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
#endif

using SadFn = uint32_t (*)(const uint8_t*, const uint8_t*, int, uint32_t);

struct Kernel {
  SadFn fn;
  const char* name;
};

Kernel ChooseKernel() {
  // RATSLAM_SAD_KERNEL=scalar|sse2 forces a slower kernel (tests and benchmarks compare them).
  const char* forced = std::getenv("RATSLAM_SAD_KERNEL");
  const std::string_view want = forced ? forced : "";
#ifdef RATSLAM_X86
  if (want != "scalar" && want != "sse2" && __builtin_cpu_supports("avx2")) {
    return {SadBoundedAvx2, "avx2"};
  }
  if (want != "scalar") return {SadBoundedSse2, "sse2"};
#endif
  return {SadBoundedScalar, "scalar"};
}

const Kernel& ActiveKernel() {
  static const Kernel kernel = ChooseKernel();
  return kernel;
}

}  // namespace

uint32_t SadBounded(const uint8_t* a, const uint8_t* b, int n_bytes, uint32_t bound) {
  return ActiveKernel().fn(a, b, n_bytes, bound);
}

uint32_t SadScalar(const uint8_t* a, const uint8_t* b, int n_bytes) {
  return SadBoundedScalar(a, b, n_bytes, UINT32_MAX);
}

const char* SadKernelName() { return ActiveKernel().name; }

}  // namespace ratslam
