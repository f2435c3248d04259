// Image folders of `replay`: ImageSequence::Open on the files the input lays out (fuzz_files.h;
// images of any format, names that are timestamps or not, or a dataset folder's lists), then
// every frame.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include <opencv2/core.hpp>

#include "datasets/sequence.h"
#include "fuzz_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  static ratsim::fuzz::ScratchFolder scratch("ratsim_fuzz_image_sequence");
  const ratsim::fs::path& folder = scratch.Reset();
  ratsim::fuzz::LayOut(folder, data, size);
  try {
    ratsim::ImageSequence seq = ratsim::ImageSequence::Open(folder, 10);
    cv::Mat image;
    double t;
    std::string name;
    while (seq.Next(&image, &t, &name)) {
    }
  } catch (const std::exception&) {
  }
  return 0;
}
