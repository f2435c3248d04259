// The whole core, Pipeline::Process, over a park-like stream of 675 frames (240x200, aerial
// preset): a downward camera flies two laps of a rounded-rectangle route over a seeded smooth
// random ground texture, about 5 px per frame, so the map learns templates on the first lap and
// recalls them (loop closures) on the second. One iteration = the whole stream through a fresh
// Pipeline; items/s = frames per second.
//   odometry:1  the route's exact motion is given as odometry (visual odometry is not run);
//   odometry:0  visual odometry measures it.
// Frames are rendered before timing. Works against the public API alone, so the same file times
// older versions of slam/ (bench/core_table.py builds one from a git revision).
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "bench_common.h"
#include "ratslam/angles.h"
#include "ratslam/params.h"
#include "ratslam/pipeline.h"

namespace {

constexpr int kFrames = 675, kWidth = 240, kHeight = 200, kWorld = 1400;

struct Stream {
  std::vector<cv::Mat> frames;
  std::vector<ratslam::Odometry> motion;  // since the previous frame
};

// Point at arc length t (pixels) along a rounded rectangle centred in the world, and its heading.
void Route(double t, double* x, double* y, double* heading) {
  constexpr double kHalfW = 380, kHalfH = 260, kR = 120;
  const double sx = 2 * (kHalfW - kR), sy = 2 * (kHalfH - kR), arc = ratslam::kPi / 2 * kR;
  const double lap = 2 * sx + 2 * sy + 4 * arc;
  t = std::fmod(t, lap);
  const double c = kWorld / 2.0;
  // Segments: bottom edge (east), corner, right edge (north), corner, top (west), corner, left.
  const double lengths[8] = {sx, arc, sy, arc, sx, arc, sy, arc};
  const double cx[4] = {c + kHalfW - kR, c + kHalfW - kR, c - kHalfW + kR, c - kHalfW + kR};
  const double cy[4] = {c - kHalfH + kR, c + kHalfH - kR, c + kHalfH - kR, c - kHalfH + kR};
  for (int k = 0; k < 8; ++k) {
    if (t > lengths[k] && k < 7) {
      t -= lengths[k];
      continue;
    }
    const int side = k / 2;
    const double h0 = side * ratslam::kPi / 2;  // heading along this side
    if (k % 2 == 0) {
      const double ex = std::cos(h0), ey = std::sin(h0);
      // Start of side `side`: end of the previous corner.
      const int prev = (side + 3) % 4;
      const double a = h0 - ratslam::kPi / 2;
      *x = cx[prev] + kR * std::cos(a) + ex * t;
      *y = cy[prev] + kR * std::sin(a) + ey * t;
      *heading = h0;
    } else {
      const double a = h0 - ratslam::kPi / 2 + t / kR;
      *x = cx[side] + kR * std::cos(a);
      *y = cy[side] + kR * std::sin(a);
      *heading = h0 + t / kR;
    }
    return;
  }
}

const Stream& ParkStream() {
  static const Stream stream = [] {
    Stream s;
    const cv::Mat world = ratsim_bench::SmoothImage(2024, kWorld, kWorld, 24);
    const double lap = 2 * 2 * (380 - 120) + 2 * 2 * (260 - 120) + 2 * ratslam::kPi * 120;
    const double step = 2 * lap / kFrames;  // two laps
    double px = 0, py = 0, ph = 0;
    for (int i = 0; i < kFrames; ++i) {
      double x, y, h;
      Route(i * step, &x, &y, &h);
      const int x0 = static_cast<int>(std::lround(x)) - kWidth / 2;
      const int y0 = static_cast<int>(std::lround(y)) - kHeight / 2;
      s.frames.push_back(world(cv::Rect(x0, y0, kWidth, kHeight)).clone());
      ratslam::Odometry o;
      if (i > 0) {
        o.translation_m = 0.05 * std::hypot(x - px, y - py);  // 5 cm per pixel
        o.rotation_rad = std::remainder(h - ph, 2 * ratslam::kPi);
      }
      s.motion.push_back(o);
      px = x, py = y, ph = h;
    }
    return s;
  }();
  return stream;
}

void BM_CoreParkStream(benchmark::State& state) {
  const Stream& s = ParkStream();
  const bool odometry = state.range(0) != 0;
  int templates = 0, experiences = 0, links = 0;
  for (auto _ : state) {
    ratslam::Pipeline pipeline(ratslam::AerialPreset());
    ratslam::FrameInput in;
    for (int i = 0; i < kFrames; ++i) {
      in.image = s.frames[i];
      if (odometry) in.odometry = s.motion[i];
      const ratslam::FrameResult r = pipeline.Process(in);
      benchmark::DoNotOptimize(r.experience_id);
    }
    templates = pipeline.templates().size();
    experiences = pipeline.experience_map().size();
    links = static_cast<int>(pipeline.experience_map().links().size());
  }
  state.SetItemsProcessed(state.iterations() * kFrames);
  state.counters["templates"] = templates;
  state.counters["experiences"] = experiences;
  state.counters["links"] = links;
}

BENCHMARK(BM_CoreParkStream)->ArgName("odometry")->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

}  // namespace
