// Image sizes read from file headers, so an image too large to decode is refused before a
// decoder allocates for it, and third-party decoders kept quiet on stderr.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>

#include <opencv2/core.hpp>

namespace ratsim {

// Largest image ratsim decodes: 16384 px a side and 64 Mpx (192 MB as 8-bit BGR). Larger
// inputs are refused as bad input instead of exhausting memory.
constexpr int kMaxImageSidePx = 16384;
constexpr std::int64_t kMaxImagePixels = std::int64_t{1} << 26;

// Width and height from the header of a PNG, JPEG, BMP, PGM/PPM/PBM or TIFF file; nothing
// when the format is not one of these or the header is malformed (the decoder then decides).
std::optional<cv::Size> ReadImageHeaderSize(const std::filesystem::path& file);

// Throws InputError "FILE: image is WxH, larger than ratsim reads (...)" for a size beyond the limits.
void CheckImageSize(const std::filesystem::path& file, cv::Size size);

// While alive, the process's stderr (fd 2) goes to /dev/null: libpng and FFmpeg print their own
// complaints before OpenCV returns the failure that ratsim reports in one line. One at a time.
class QuietStderr {
 public:
  QuietStderr();
  ~QuietStderr();
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  int saved_ = -1;
};

}  // namespace ratsim
