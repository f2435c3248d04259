// Whole Pipeline::Process per frame at 240x200 (aerial preset), with about 1,000 templates.
//
// A seeded smooth random "world" image stands in for the ground seen by a downward camera.
// Warm-up: independent seeded random frames until 1,000 templates are stored; their contrast is
// reduced so that consecutive ones differ by less than the corrupted-frame gate's threshold.
// Timing: the camera flies a circle through the world, about 6 px per frame (inside the odometry search range), so
// frames mostly recall, visual odometry tracks real motion and the map sees revisits. The
// template count grows slowly while timing; the counters report it at the end.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "bench_common.h"
#include "ratslam/angles.h"
#include "ratslam/params.h"
#include "ratslam/pipeline.h"

namespace {

constexpr int kWidth = 240, kHeight = 200, kWorld = 2000;
constexpr double kContrast = 0.6;

void BM_PipelineProcess(benchmark::State& state) {
  const cv::Mat world = ratsim_bench::SmoothImage(99, kWorld, kWorld, 40);
  ratslam::Pipeline pipeline(ratslam::AerialPreset());
  ratslam::FrameInput in;
  for (uint32_t i = 0; i < 3000 && pipeline.templates().size() < 1000; ++i) {
    ratsim_bench::SmoothImage(1000 + i, kWidth, kHeight, 20).convertTo(in.image, CV_8U, kContrast,
                                                                       128 * (1 - kContrast));
    pipeline.Process(in);
  }
  const int templates_before = pipeline.templates().size();

  std::vector<cv::Mat> path;
  const int steps = 600;
  const double radius = 600, c = kWorld / 2.0;
  for (int k = 0; k < steps; ++k) {
    const double a = 2 * ratslam::kPi * k / steps;
    const int x = static_cast<int>(std::lround(c + radius * std::cos(a))) - kWidth / 2;
    const int y = static_cast<int>(std::lround(c + radius * std::sin(a))) - kHeight / 2;
    path.push_back(world(cv::Rect(x, y, kWidth, kHeight)).clone());
  }
  size_t k = 0;
  for (auto _ : state) {
    in.image = path[k];
    k = (k + 1) % path.size();
    const ratslam::FrameResult r = pipeline.Process(in);
    benchmark::DoNotOptimize(r.experience_id);
  }
  state.counters["templates_start"] = templates_before;
  state.counters["templates_end"] = pipeline.templates().size();
  state.counters["experiences_end"] = pipeline.experience_map().size();
  state.counters["links_end"] = static_cast<double>(pipeline.experience_map().links().size());
}

BENCHMARK(BM_PipelineProcess)->Unit(benchmark::kMillisecond);

}  // namespace
