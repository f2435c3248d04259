// ViewTemplates::Prepare on a 240x200 frame at the aerial settings (blur radius 5 px, 32x32
// template, 24x24 sub frame, 81 shifts): blur, area reduction, normalisation and shifted blocks.
// BM_PrepareFrameOpenCv times the same steps through OpenCV's calls, as Prepare made them before
// GaussianBlurReflect and ResizeArea (same bytes, checked here once per run).
#include <benchmark/benchmark.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "bench_common.h"
#include "ratslam/image.h"
#include "ratslam/params.h"
#include "ratslam/view_templates.h"

namespace {

cv::Mat Frame() { return ratsim_bench::SmoothImage(7, 240, 200, 20); }

void BM_PrepareFrame(benchmark::State& state) {
  const ratslam::ViewTemplates templates(ratslam::AerialPreset().templates);
  const cv::Mat gray = Frame();
  for (auto _ : state) {
    ratslam::PreparedFrame f = templates.Prepare(gray);
    benchmark::DoNotOptimize(f.shifted.data());
  }
}

// Blur and reduction through OpenCV, the rest as Prepare does it.
cv::Mat SmallOpenCv(const cv::Mat& gray, const ratslam::ViewTemplateParams& p) {
  cv::Mat blurred, small;
  const int k = 2 * static_cast<int>(std::lround(p.blur_radius_px)) + 1;
  cv::GaussianBlur(gray, blurred, cv::Size(k, k), 0, 0, cv::BORDER_REFLECT);
  cv::resize(blurred, small, cv::Size(p.template_size_px, p.template_size_px), 0, 0, cv::INTER_AREA);
  return small;
}

void BM_PrepareFrameOpenCv(benchmark::State& state) {
  const ratslam::ViewTemplateParams p = ratslam::AerialPreset().templates;
  const ratslam::ViewTemplates templates(p);
  const cv::Mat gray = Frame();
  // The template this path makes is the one Prepare makes.
  const ratslam::PreparedFrame reference = templates.Prepare(gray);
  const cv::Mat small = ratslam::NormaliseMean(SmallOpenCv(gray, p));
  if (cv::countNonZero(small != reference.image) != 0) state.SkipWithError("templates differ");
  const int s = p.subframe_px, sigma = p.offset_range_px, c = (p.template_size_px - s) / 2;
  for (auto _ : state) {
    const cv::Mat image = ratslam::NormaliseMean(SmallOpenCv(gray, p));
    const double contrast = ratslam::Contrast(image) + ratslam::Contrast(gray);
    // 81 shifted copies, as before.
    std::vector<uint8_t> blocks(static_cast<size_t>(2 * sigma + 1) * (2 * sigma + 1) * 576, 0);
    uint8_t* out = blocks.data();
    for (int dy = -sigma; dy <= sigma; ++dy) {
      for (int dx = -sigma; dx <= sigma; ++dx, out += 576) {
        for (int y = 0; y < s; ++y) {
          const uint8_t* row = image.ptr<uint8_t>(c + dy + y) + c + dx;
          std::copy(row, row + s, out + y * s);
        }
      }
    }
    benchmark::DoNotOptimize(blocks.data());
    benchmark::DoNotOptimize(contrast);
  }
}

BENCHMARK(BM_PrepareFrame)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PrepareFrameOpenCv)->Unit(benchmark::kMicrosecond);

}  // namespace
