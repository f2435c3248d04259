// PNG files: the one writer the tools use for figures, renders, dataset images and the sample.
// The bytes depend on the compression setting, so every caller states it (or takes OpenCV's
// default) and the same image always gives the same file.
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>

namespace ratsim {

struct PngOptions {
  // zlib level 0-9 with zlib's default strategy; kOpenCvDefault: OpenCV's own default (fastest
  // level, run-length strategy, sub filter), which gives different bytes from any explicit level.
  static constexpr int kOpenCvDefault = -1;
  int compression = kOpenCvDefault;
  bool create_folder = true;  // create the file's folder first when it is missing
};

// Writes `image` (8-bit BGR/grey or 16-bit grey) as a PNG at `file`. Throws std::runtime_error
// naming the file when it cannot be encoded or written.
void WritePng(const std::filesystem::path& file, const cv::Mat& image,
              const PngOptions& options = {});

}  // namespace ratsim
