#include "ratsim/sim/faults.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "parallel_rows.h"
#include "pixel_rng.h"
#include "ratsim/sim/seeded_random.h"

namespace ratsim::sim {
namespace {

using detail::PixelRng;

// std::clamp(std::lround(v), 0, 255) without the library call (a tenth of a lab frame's time):
// the same value for every v, NaN included (0), since v - trunc(v) is exact below 2^52.
uint8_t Saturate(double v) {
  if (!(v > 0)) return 0;
  if (v >= 254.5) return 255;
  const int t = static_cast<int>(v);
  return static_cast<uint8_t>(t + (v - t >= 0.5 ? 1 : 0));
}

bool Chance(std::mt19937_64& rng, double p) { return Uniform01(rng) < p; }

// Rows [y0, y1) of bgr replaced by interference snow mixed with what was there.
void Snow(cv::Mat* bgr, int y0, int y1, double mix, std::mt19937_64& rng) {
  for (int y = y0; y < y1; ++y) {
    auto* row = bgr->ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr->cols; ++x) {
      const double s = 255 * Uniform01(rng);  // grey snow: all channels alike
      for (int c = 0; c < 3; ++c) row[x][c] = Saturate((1 - mix) * row[x][c] + mix * s);
    }
  }
}

}  // namespace

const char* FrameFaultName(FrameFault f) {
  switch (f) {
    case FrameFault::kNone: return "none";
    case FrameFault::kDropped: return "dropped";
    case FrameFault::kNoiseBands: return "noise_bands";
    case FrameFault::kTearing: return "tearing";
    case FrameFault::kFrozen: return "frozen";
    case FrameFault::kColourShift: return "colour_shift";
    case FrameFault::kSnow: return "snow";
  }
  return "unknown";
}

void ApplyFrameFault(FrameFault fault, const cv::Mat& previous, cv::Mat* bgr, std::mt19937_64& rng) {
  CV_Assert(bgr && bgr->type() == CV_8UC3);
  const bool have_previous = !previous.empty() && previous.size() == bgr->size() &&
                             previous.type() == bgr->type();
  switch (fault) {
    case FrameFault::kNone:
    case FrameFault::kDropped:
      return;
    case FrameFault::kNoiseBands: {
      const int bands = 1 + static_cast<int>(Uniform01(rng) * 3);
      for (int b = 0; b < bands; ++b) {
        const int h = std::max(2, static_cast<int>(bgr->rows * UniformIn(rng, 0.05, 0.2)));
        const int y0 = static_cast<int>(Uniform01(rng) * (bgr->rows - h));
        Snow(bgr, y0, y0 + h, UniformIn(rng, 0.5, 0.9), rng);
      }
      return;
    }
    case FrameFault::kTearing: {
      if (!have_previous) return;
      const int y0 = static_cast<int>(bgr->rows * UniformIn(rng, 0.2, 0.8));
      const int shift = static_cast<int>(bgr->cols * UniformIn(rng, -0.2, 0.2));
      for (int y = y0; y < bgr->rows; ++y) {
        const auto* src = previous.ptr<cv::Vec3b>(y);
        auto* dst = bgr->ptr<cv::Vec3b>(y);
        for (int x = 0; x < bgr->cols; ++x) {
          dst[x] = src[((x - shift) % bgr->cols + bgr->cols) % bgr->cols];
        }
      }
      return;
    }
    case FrameFault::kFrozen:
      if (have_previous) previous.copyTo(*bgr);
      return;
    case FrameFault::kColourShift: {
      const double g[3] = {UniformIn(rng, 0.5, 1.5), UniformIn(rng, 0.5, 1.5), UniformIn(rng, 0.5, 1.5)};
      for (int y = 0; y < bgr->rows; ++y) {
        auto* row = bgr->ptr<cv::Vec3b>(y);
        for (int x = 0; x < bgr->cols; ++x) {
          for (int c = 0; c < 3; ++c) row[x][c] = Saturate(g[c] * row[x][c]);
        }
      }
      return;
    }
    case FrameFault::kSnow:
      Snow(bgr, 0, bgr->rows, UniformIn(rng, 0.7, 1.0), rng);
      return;
  }
}

RadioLink::RadioLink(const RadioLinkConfig& config, std::uint64_t seed)
    : config_(config), rng_(MixSeed(seed, 0x4c494e4b /* "LINK" */)) {}

double RadioLink::Scaled(double p) const { return std::clamp(p * config_.interference, 0.0, 1.0); }

bool RadioLink::LineOfSightBlocked(const World& world, const std::array<double, 3>& vehicle_m) const {
  const auto& b = config_.base_station_m;
  const std::array<double, 3> d = {b[0] - vehicle_m[0], b[1] - vehicle_m[1], b[2] - vehicle_m[2]};
  const double dist = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (dist < 1e-9) return false;
  const std::array<double, 3> u = {d[0] / dist, d[1] / dist, d[2] / dist};
  const double hit = CastRay(world, vehicle_m, u, config_.blocking_groups);
  return hit >= 0 && hit < dist - config_.station_clearance_m;
}

FrameFault RadioLink::Next(bool blocked, const FrameFaultRates& rates) {
  // State transition first, then what this frame suffers in the new state.
  if (bad_) {
    bad_ = !Chance(rng_, config_.leave_bad);
  } else {
    bad_ = Chance(rng_, Scaled(blocked ? config_.enter_bad_blocked : config_.enter_bad_clear));
  }
  if (Chance(rng_, Scaled(bad_ ? config_.drop_bad : config_.drop_good))) return FrameFault::kDropped;
  if (!Chance(rng_, Scaled(bad_ ? config_.degrade_bad : config_.degrade_good))) return FrameFault::kNone;
  // Which degradation: in proportion to the rates (uniform over all when every rate is 0).
  const double w[5] = {rates.noise_bands, rates.tearing, rates.frozen, rates.colour_shift, rates.snow};
  const FrameFault kinds[5] = {FrameFault::kNoiseBands, FrameFault::kTearing, FrameFault::kFrozen,
                               FrameFault::kColourShift, FrameFault::kSnow};
  double total = 0;
  for (double v : w) total += v;
  const double pick = Uniform01(rng_) * (total > 0 ? total : 5.0);
  double acc = 0;
  for (int i = 0; i < 5; ++i) {
    acc += total > 0 ? w[i] : 1.0;
    if (pick < acc) return kinds[i];
  }
  return kinds[4];
}

namespace {

// Images from this many pixels up draw their noise on OpenCV's threads; below, the threads'
// start-up costs more than they save.
constexpr int kParallelNoisePixels = 1 << 15;

// Runs row_noise(rng, row) for every row of an image of rows x cols.
//   kImage: one stream in row order. On several threads, a first pass only steps the stream
//           through each row (row_draws(rng, row) takes the draws row_noise would) and keeps the
//           state at every row's start; the rows then run in parallel from those states, so each
//           pixel gets the same draws as in the one sequential pass, to the byte.
//   kRow:   a stream of each row's own, rows in parallel.
template <class RowNoise, class RowDraws>
void ForEachNoisyRow(int rows, int cols, std::mt19937_64& engine, NoiseStreams streams,
                     const RowNoise& row_noise, const RowDraws& row_draws) {
  const bool parallel = rows * cols >= kParallelNoisePixels && cv::getNumThreads() > 1;
  if (streams == NoiseStreams::kImage) {
    PixelRng rng(engine);
    if (!parallel) {
      for (int y = 0; y < rows; ++y) row_noise(rng, y);
      return;
    }
    std::vector<PixelRng> row_start;
    row_start.reserve(static_cast<size_t>(rows));
    for (int y = 0; y < rows; ++y) {
      row_start.push_back(rng);
      row_draws(rng, y);
    }
    detail::ParallelRows(cv::Range(0, rows), [&](const cv::Range& range) {
      for (int y = range.start; y < range.end; ++y) {
        PixelRng r = row_start[static_cast<size_t>(y)];
        row_noise(r, y);
      }
    });
    return;
  }
  const uint64_t seed = engine();
  auto body = [&](const cv::Range& range) {
    for (int y = range.start; y < range.end; ++y) {
      PixelRng rng(PixelRng::RowSeed(seed, y));
      row_noise(rng, y);
    }
  };
  if (parallel) {
    detail::ParallelRows(cv::Range(0, rows), body);
  } else {
    body(cv::Range(0, rows));
  }
}

}  // namespace

const char* NoiseStreamsName(NoiseStreams s) { return s == NoiseStreams::kRow ? "row" : "image"; }

void ApplyCameraNoise(const CameraNoiseConfig& config, cv::Mat* bgr, std::mt19937_64& engine,
                      NoiseStreams streams) {
  CV_Assert(bgr && bgr->type() == CV_8UC3);
  const int cols = bgr->cols;
  const auto noise = [&](PixelRng& rng, int y) {
    auto* row = bgr->ptr<cv::Vec3b>(y);
    for (int x = 0; x < cols; ++x) {
      for (int c = 0; c < 3; ++c) {
        const double n = config.read_noise_sigma > 0 ? config.read_noise_sigma * rng.Gaussian() : 0.0;
        row[x][c] = Saturate(config.exposure_gain * row[x][c] + n);
      }
    }
  };
  // One draw per channel with read noise, none without.
  const int draws_per_row = config.read_noise_sigma > 0 ? 3 * cols : 0;
  const auto draws = [&](PixelRng& rng, int) {
    for (int k = 0; k < draws_per_row; ++k) rng.Next();
  };
  ForEachNoisyRow(bgr->rows, cols, engine, streams, noise, draws);
}

void ApplyDepthNoise(const DepthNoiseConfig& config, cv::Mat* depth_m, std::mt19937_64& engine,
                     NoiseStreams streams) {
  CV_Assert(depth_m && depth_m->type() == CV_32F);
  const int cols = depth_m->cols;
  const auto noise = [&](PixelRng& rng, int y) {
    float* row = depth_m->ptr<float>(y);
    for (int x = 0; x < cols; ++x) {
      const double z = row[x];
      if (!(z >= config.min_range_m && z <= config.max_range_m) || rng.Uniform() < config.missing_prob) {
        row[x] = 0;  // no return
        continue;
      }
      const double dz = z - config.min_range_m;
      const double sigma = config.sigma_a_m + config.sigma_b_per_m * dz * dz;
      row[x] = static_cast<float>(std::max(config.min_range_m, z + sigma * rng.Gaussian()));
    }
  };
  // The same draws without the arithmetic: a return's test, then its Gaussian if it returned.
  const auto draws = [&](PixelRng& rng, int y) {
    const float* row = depth_m->ptr<float>(y);
    for (int x = 0; x < cols; ++x) {
      const double z = row[x];
      if (!(z >= config.min_range_m && z <= config.max_range_m) || rng.Uniform() < config.missing_prob) continue;
      rng.Next();
    }
  };
  ForEachNoisyRow(depth_m->rows, cols, engine, streams, noise, draws);
}

void ApplyLaserNoise(const LaserNoiseConfig& config, double max_range_m, LaserScan* scan,
                     std::mt19937_64& rng) {
  for (size_t i = 0; i < scan->ranges_m.size(); ++i) {
    if (scan->status[i] != RangeStatus::kHit) continue;
    if (Chance(rng, config.max_range_return_prob)) {
      scan->ranges_m[i] = max_range_m;
      scan->status[i] = RangeStatus::kNoReturn;
      continue;
    }
    scan->ranges_m[i] = std::clamp(scan->ranges_m[i] + config.sigma_m * Gaussian(rng), 0.0, max_range_m);
  }
}

void ApplySonarNoise(const SonarNoiseConfig& config, double max_range_m, SonarReading* reading,
                     std::mt19937_64& rng) {
  for (size_t i = 0; i < reading->ranges_m.size(); ++i) {
    if (reading->status[i] != RangeStatus::kHit) continue;
    if (Chance(rng, config.specular_miss_prob)) {
      reading->ranges_m[i] = max_range_m;
      reading->status[i] = RangeStatus::kNoReturn;
      continue;
    }
    reading->ranges_m[i] =
        std::clamp(reading->ranges_m[i] + config.sigma_m * Gaussian(rng), 0.0, max_range_m);
  }
}

void ApplyOdometryNoise(const OdometryNoiseConfig& config, double* translation_m,
                        double* rotation_rad, std::mt19937_64& rng) {
  const double n1 = Gaussian(rng), n2 = Gaussian(rng), n3 = Gaussian(rng);
  const double t = *translation_m;
  *translation_m = t * (1 + config.translation_rel_sigma * n1);
  *rotation_rad = *rotation_rad * (1 + config.rotation_rel_sigma * n2) +
                  config.rotation_per_m_sigma_rad * std::fabs(t) * n3;
}

}  // namespace ratsim::sim
