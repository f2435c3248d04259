// Portable seeded random numbers: std::mt19937_64 is specified bit-exactly by the standard, the
// std:: distributions are not (libstdc++ and libc++ give different numbers), so the mapping from
// raw engine output to uniform and Gaussian samples is written here.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include "ratsim/geometry/angles.h"

namespace ratsim::sim {

// Uniform in [0, 1) from the top 53 bits of one engine output.
inline double Uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// Uniform in [lo, hi).
inline double UniformIn(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * Uniform01(rng);
}

// Standard normal by Box-Muller (one sample per call, two engine outputs; no cached state so a
// copy of the engine reproduces the stream exactly).
inline double Gaussian(std::mt19937_64& rng) {
  const double u1 = 1.0 - Uniform01(rng);  // (0, 1]: log is finite
  const double u2 = Uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * geometry::kPi * u2);
}

// Mixes a seed with a stream / index into a new well-spread seed (splitmix64 finaliser), so that
// per-lap engines are independent and can be built in any order.
inline std::uint64_t MixSeed(std::uint64_t seed, std::uint64_t stream, std::uint64_t index = 0) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1) + 0xBF58476D1CE4E5B9ull * (index + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace ratsim::sim
