// The per-pixel noise stream of the camera noise, the faults and the analog video link (private
// to sim/src).
#pragma once

#include <cstdint>
#include <random>

namespace ratsim::sim::detail {

// Per-pixel noise needs ~10^6 draws a frame: a xoshiro256** stream (seeded from the caller's
// engine, so still reproducible) is several times cheaper per draw than mt19937_64.
class PixelRng {
 public:
  explicit PixelRng(std::mt19937_64& seed_from) : PixelRng(seed_from()) {}
  explicit PixelRng(uint64_t seed) {
    uint64_t x = seed;
    for (uint64_t& v : s_) {  // splitmix64 expands one seed into the state
      x += 0x9E3779B97F4A7C15ull;
      uint64_t z = x;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      v = z ^ (z >> 31);
    }
  }
  uint64_t Next() {
    const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }
  // The seed of row `row`'s own stream in an image whose noise draws one `seed`: hashed, so that
  // neighbouring rows' states do not overlap as consecutive splitmix seeds would.
  static uint64_t RowSeed(uint64_t seed, int row) {
    return Mix(seed ^ Mix(0x9E3779B97F4A7C15ull * (static_cast<uint64_t>(row) + 1)));
  }
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  // Approximately standard normal: four 16-bit uniforms summed (Irwin-Hall), centred and
  // scaled. Bounded at +-3.46 sigma, which sensor noise does not miss; no log or cos.
  double Gaussian() {
    const uint64_t r = Next();
    const double sum = static_cast<double>((r & 0xFFFF) + ((r >> 16) & 0xFFFF) +
                                           ((r >> 32) & 0xFFFF) + (r >> 48));
    constexpr double kMean = 2.0 * 65535.0, kSigma = 65535.0 * 0.5773502691896258;  // sqrt(4/12)
    return (sum - kMean) / kSigma;
  }

 private:
  static uint64_t Mix(uint64_t z) {  // splitmix64's finaliser
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
};

}  // namespace ratsim::sim::detail
