// Saved map state (map_state.bin, what `replay --load-state` reads): Pipeline::Load. A state it
// accepts must save again and go on processing frames.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <exception>
#include <sstream>
#include <string>

#include <opencv2/core.hpp>

#include "ratslam/pipeline.h"
#include "ratslam/serialization.h"

// Every section carries a CRC-32 (format 3), so almost every mutation would stop at the first
// check: after mutating, the CRCs of the sections whose lengths still fit are made right again,
// and the fuzzer reaches the parsers behind them.
namespace {
constexpr size_t kMagicBytes = 16;  // "RATSLAM-STATE-3\n"

void RepairCrcs(std::uint8_t* data, size_t size) {
  for (size_t at = kMagicBytes; at + 16 <= size;) {
    std::uint64_t length = 0;
    std::memcpy(&length, data + at + 4, sizeof(length));
    if (length > size - at - 16) return;
    const std::uint32_t crc = ratslam::Crc32(data + at, 12 + static_cast<size_t>(length));  // tag, length, payload
    std::memcpy(data + at + 12 + length, &crc, sizeof(crc));
    at += 16 + static_cast<size_t>(length);
  }
}
}  // namespace

extern "C" size_t LLVMFuzzerMutate(std::uint8_t* data, size_t size, size_t max_size);

extern "C" size_t LLVMFuzzerCustomMutator(std::uint8_t* data, size_t size, size_t max_size,
                                          unsigned int /*seed*/) {
  size = LLVMFuzzerMutate(data, size, max_size);
  RepairCrcs(data, size);
  return size;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  std::optional<ratslam::Pipeline> p;
  try {
    p.emplace(ratslam::Pipeline::Load(in));
  } catch (const std::exception&) {
    return 0;
  }
  std::ostringstream out;
  p->Save(out);
  // One frame through every stage of the loaded map (odometry given: no second frame needed).
  const ratslam::PipelineParams& params = p->params();
  ratslam::FrameInput frame;
  frame.image = cv::Mat(params.odometry.image_height_px, params.odometry.image_width_px, CV_8U);
  cv::randu(frame.image, 0, 256);
  frame.odometry = ratslam::Odometry{0.1, 0.01};
  for (const ratslam::SensorSpec& s : params.fusion.sensors) {
    frame.sensors[s.name] = std::vector<float>(static_cast<size_t>(s.length), 0.5f);
  }
  try {
    p->Process(frame);
  } catch (const std::invalid_argument&) {
    // An image or reading the parameters reject (e.g. a size they cannot take) is not the
    // loader's business.
  }
  return 0;
}
