#include "common/png_file.h"

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <vector>

namespace ratsim {

void WritePng(const std::filesystem::path& file, const cv::Mat& image, const PngOptions& options) {
  if (options.create_folder && !file.parent_path().empty()) {
    std::error_code ec;  // a failure shows as the write failing below, naming the file
    std::filesystem::create_directories(file.parent_path(), ec);
  }
  // Encoded in memory and written with one call: the same bytes as cv::imwrite with the same
  // parameters, and a clear error for either step.
  std::vector<int> params;
  if (options.compression != PngOptions::kOpenCvDefault)
    params = {cv::IMWRITE_PNG_COMPRESSION, options.compression};
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", image, bytes, params))
    throw std::runtime_error(file.string() + ": PNG encoding failed");
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) throw std::runtime_error(file.string() + ": write failed");
}

}  // namespace ratsim
