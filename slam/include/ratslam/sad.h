// Sum of absolute differences of byte blocks: the inner loop of template matching and patch
// tracking. Blocks are padded to a multiple of kSadChunkBytes with equal bytes, so padding adds 0.
#pragma once

#include <cstddef>
#include <cstdint>

namespace ratslam {

constexpr int kSadChunkBytes = 64;

// Bytes a block of n values occupies once padded to whole chunks.
constexpr int PaddedBlockBytes(int n) {
  return (n + kSadChunkBytes - 1) / kSadChunkBytes * kSadChunkBytes;
}

// SAD of two padded blocks of n_bytes (a multiple of kSadChunkBytes). Stops early and returns a
// value >= bound as soon as the running sum reaches bound; returns the exact SAD when it is below
// bound. Uses AVX2 when the CPU has it, else SSE2, else scalar code: all give the same integers.
uint32_t SadBounded(const uint8_t* a, const uint8_t* b, int n_bytes, uint32_t bound);

// Smallest SAD between centre and several blocks, in one call: exactly the loop
//   for (i = 0; i < n_order; ++i) {
//     const uint32_t s = SadBounded(blocks + order[i] * n_bytes, centre, n_bytes, bound);
//     if (s < bound) { bound = s; *best = order[i]; }
//   }
//   return bound;
// (template matching over all shifts). The AVX2 version keeps the centre's first 128 bytes in
// registers and avoids a call per block; it gives the same result and the same *best.
uint32_t MinSadBounded(const uint8_t* blocks, const int* order, int n_order, const uint8_t* centre,
                       int n_bytes, uint32_t bound, int* best);

// Reference implementation, for tests.
uint32_t SadScalar(const uint8_t* a, const uint8_t* b, int n_bytes);

// Name of the kernel SadBounded uses on this CPU ("avx2", "sse2" or "scalar").
const char* SadKernelName();

}  // namespace ratslam
