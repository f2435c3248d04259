// Per-frame template matching: ViewTemplates against N stored templates.
//
// Stored templates come from seeded smooth random images, added with ViewTemplates::Learn (no
// matching, so building 20,000 is quick). Recall: Process() on a slightly perturbed copy of
// template N/2 (pixel noise and a one-pixel shift at input resolution), expectation on; the
// benchmark checks that it recalls that template. Templates before N/2 are scanned against the
// loose bound of a poor best-so-far, those after it against the tight bound of the match.
// Novel: Match() (the matching step of Process, without learning, so N stays fixed) on a fresh
// random image that matches nothing: the worst case, the bound never gets tight.
//
// Counter time_per_template = time per frame / N.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <utility>

#include "bench_common.h"
#include "ratslam/params.h"
#include "ratslam/sad.h"
#include "ratslam/view_templates.h"

namespace {

using ratslam::PreparedFrame;
using ratslam::ViewTemplateParams;
using ratslam::ViewTemplates;

constexpr int kInputWidth = 120, kInputHeight = 100;  // any size works; Prepare() resizes
constexpr int kCell = 12;
constexpr uint32_t kSeed = 20240601;

ViewTemplateParams Settings(int preset) {
  // 0: Milford et al. 2011 (32x32, s = 24, sigma = 4: 81 shifts of 576 pixels);
  // 1: Milford & Wyeth 2010 (32x32, s = 30, sigma = 1: 9 shifts of 900 pixels).
  return preset == 0 ? ratslam::AerialPreset().templates : ratslam::RoadPreset().templates;
}

cv::Mat StoredImage(int i) {
  return ratsim_bench::SmoothImage(kSeed + static_cast<uint32_t>(i), kInputWidth, kInputHeight,
                                   kCell);
}

// Template sets are built once per (settings, N) and reused by the recall and novel cases.
const ViewTemplates& Stored(int preset, int n) {
  static std::map<std::pair<int, int>, std::unique_ptr<ViewTemplates>> cache;
  auto& slot = cache[{preset, n}];
  if (!slot) {
    slot = std::make_unique<ViewTemplates>(Settings(preset));
    for (int i = 0; i < n; ++i) slot->Learn(slot->Prepare(StoredImage(i)), i);
  }
  return *slot;
}

PreparedFrame RecallQuery(const ViewTemplates& vt, int target) {
  cv::Mat image = StoredImage(target);
  cv::Mat shifted;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, 1, 0, 1, 0);  // one pixel right
  cv::warpAffine(image, shifted, m, image.size(), cv::INTER_NEAREST, cv::BORDER_REPLICATE);
  return vt.Prepare(ratsim_bench::AddNoise(shifted, kSeed ^ 0x5eed, 3.0));
}

void SetCounters(benchmark::State& state, int n) {
  state.counters["templates"] = n;
  state.counters["time_per_template"] =
      benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate |
                                benchmark::Counter::kInvert);
  state.SetLabel(ratslam::SadKernelName());
}

void BM_TemplateRecall(benchmark::State& state) {
  const int preset = static_cast<int>(state.range(0));
  const int n = static_cast<int>(state.range(1));
  ViewTemplates vt = Stored(preset, n);  // a copy: Process() updates thresholds
  const int target = n / 2;
  const PreparedFrame query = RecallQuery(vt, target);
  int64_t frame = n;
  const ratslam::TemplateMatch first = vt.Process(query, frame++);
  if (first.learnt || first.id != target) {
    state.SkipWithError("query frame was not recalled as its template");
    return;
  }
  for (auto _ : state) {
    const ratslam::TemplateMatch m = vt.Process(query, frame++);
    benchmark::DoNotOptimize(m.id);
  }
  if (vt.size() != n) state.SkipWithError("template set grew while timing");
  SetCounters(state, n);
}

void BM_TemplateNovel(benchmark::State& state) {
  const int preset = static_cast<int>(state.range(0));
  const int n = static_cast<int>(state.range(1));
  const ViewTemplates& vt = Stored(preset, n);
  const PreparedFrame query =
      vt.Prepare(ratsim_bench::SmoothImage(kSeed - 1, kInputWidth, kInputHeight, kCell));
  double ratio = 0;
  vt.Match(query, &ratio);
  if (!(ratio >= 1.0)) {
    state.SkipWithError("novel frame matched a stored template");
    return;
  }
  for (auto _ : state) {
    const ratslam::TemplateMatch m = vt.Match(query, &ratio);
    benchmark::DoNotOptimize(m.best_id);
  }
  SetCounters(state, n);
}

void TemplateArgs(benchmark::internal::Benchmark* b) {
  b->ArgNames({"seed", "templates"});
  for (int preset : {0, 1}) {
    for (int n : {100, 1000, 5000, 20000}) b->Args({preset, n});
  }
  b->Unit(benchmark::kMicrosecond);
}

BENCHMARK(BM_TemplateRecall)->Apply(TemplateArgs);
BENCHMARK(BM_TemplateNovel)->Apply(TemplateArgs);

}  // namespace
