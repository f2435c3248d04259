// Visual odometry per frame at 240x200 (aerial preset): two patch searches over +-10 px.
// Frames alternate between two crops of a smooth random world 5 px apart.
#include <benchmark/benchmark.h>

#include "bench_common.h"
#include "ratslam/params.h"
#include "ratslam/visual_odometry.h"

namespace {

void BM_VisualOdometry(benchmark::State& state) {
  const ratslam::VisualOdometryParams p = ratslam::AerialPreset().odometry;
  const cv::Mat world = ratsim_bench::SmoothImage(42, 600, 600, 40);
  const cv::Mat a = world(cv::Rect(100, 100, p.image_width_px, p.image_height_px)).clone();
  const cv::Mat b = world(cv::Rect(104, 103, p.image_width_px, p.image_height_px)).clone();
  ratslam::VisualOdometry vo(p);
  vo.Process(a);
  bool flip = false;
  for (auto _ : state) {
    const ratslam::VisualOdometryResult r = vo.Process(flip ? a : b);
    flip = !flip;
    benchmark::DoNotOptimize(r.odometry.translation_m);
  }
}

BENCHMARK(BM_VisualOdometry)->Unit(benchmark::kMicrosecond);

}  // namespace
