// Matching against many templates: ViewTemplates::Match (every template in order, bounded SAD)
// against TemplateSearch::Match (coarse lower bounds first; the same result, checked per run).
// Templates as in bench_view_templates.cpp: seeded smooth random images at the aerial settings.
// recall: a noisy one-pixel-shifted copy of template N/2; novel: an image that matches nothing.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>

#include "bench_common.h"
#include "ratslam/params.h"
#include "ratslam/template_search.h"
#include "ratslam/view_templates.h"

namespace {

struct Set {
  std::unique_ptr<ratslam::ViewTemplates> vt;
  std::unique_ptr<ratslam::TemplateSearch> search;
  ratslam::PreparedFrame recall, novel;
};

const Set& Templates(int n) {
  static std::map<int, Set> sets;
  auto it = sets.find(n);
  if (it != sets.end()) return it->second;
  Set s;
  const ratslam::ViewTemplateParams p = ratslam::AerialPreset().templates;
  s.vt = std::make_unique<ratslam::ViewTemplates>(p);
  cv::Mat target;
  for (int i = 0; i < n; ++i) {
    const cv::Mat image = ratsim_bench::SmoothImage(500000 + i, 240, 200, 20);
    if (i == n / 2) target = image;
    s.vt->Learn(s.vt->Prepare(image), i);
  }
  s.search = std::make_unique<ratslam::TemplateSearch>(p);
  s.search->Sync(*s.vt);
  cv::Mat moved;
  cv::copyMakeBorder(target(cv::Rect(1, 0, 239, 200)), moved, 0, 0, 0, 1, cv::BORDER_REPLICATE);
  s.recall = s.vt->Prepare(ratsim_bench::AddNoise(moved, 9, 3.0));
  s.novel = s.vt->Prepare(ratsim_bench::SmoothImage(42, 240, 200, 20));
  return sets.emplace(n, std::move(s)).first->second;
}

void BM_TemplateSearch(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const bool recall = state.range(1) != 0, fast = state.range(2) != 0;
  const Set& s = Templates(n);
  const ratslam::PreparedFrame& frame = recall ? s.recall : s.novel;
  const ratslam::TemplateMatch brute = s.vt->Match(frame);
  const ratslam::TemplateMatch check = s.search->Match(*s.vt, frame);
  if (check.best_id != brute.best_id || check.score != brute.score ||
      check.shift_x_px != brute.shift_x_px || check.shift_y_px != brute.shift_y_px) {
    state.SkipWithError("TemplateSearch differs from ViewTemplates::Match");
    return;
  }
  if (recall && brute.best_id != n / 2) state.SkipWithError("the copy was not recalled");
  for (auto _ : state) {
    const ratslam::TemplateMatch m = fast ? s.search->Match(*s.vt, frame) : s.vt->Match(frame);
    benchmark::DoNotOptimize(m.best_id);
  }
  state.counters["exact"] = fast ? s.search->last_exact() : n;
}

BENCHMARK(BM_TemplateSearch)
    ->ArgNames({"templates", "recall", "fast"})
    ->ArgsProduct({{256, 1000, 10000, 100000}, {1, 0}, {1, 0}})
    ->Unit(benchmark::kMillisecond);

}  // namespace
