// TUM RGB-D folders (rgb.txt, groundtruth.txt, a ratsim export's timeline.csv and
// evaluation.json): ReadTumRgbdFolder over the files the input lays out (fuzz_files.h), then the
// association replay makes.
#include <cstddef>
#include <cstdint>
#include <exception>

#include "datasets/dataset_import.h"
#include "fuzz_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  static ratsim::fuzz::ScratchFolder scratch("ratsim_fuzz_tum_rgbd");
  const ratsim::fs::path& folder = scratch.Reset();
  ratsim::fuzz::LayOut(folder, data, size);
  ratsim::DatasetListing listing;
  try {
    listing = ratsim::ReadTumRgbdFolder(folder);
  } catch (const std::exception&) {
    return 0;
  }
  (void)ratsim::AssociateNearest(listing.groundtruth, listing.timestamps_s, ratsim::kDatasetTruthMaxGapS);
  return 0;
}
