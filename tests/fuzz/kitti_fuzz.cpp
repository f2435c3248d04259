// KITTI odometry folders: ReadKittiFolder on sequences/00 of the files the input lays out
// (fuzz_files.h): sequences/00/times.txt, sequences/00/image_0/*.png, poses beside them
// (sequences/00/poses.txt, a ratsim export) or in KITTI's poses/00.txt, timeline.csv and
// evaluation.json.
#include <cstddef>
#include <cstdint>
#include <exception>

#include "datasets/dataset_import.h"
#include "fuzz_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  static ratsim::fuzz::ScratchFolder scratch("ratsim_fuzz_kitti");
  const ratsim::fs::path& root = scratch.Reset();
  ratsim::fuzz::LayOut(root, data, size);
  ratsim::DatasetListing listing;
  try {
    listing = ratsim::ReadKittiFolder(root / "sequences" / "00");
  } catch (const std::exception&) {
    return 0;
  }
  (void)ratsim::AssociateNearest(listing.groundtruth, listing.timestamps_s, ratsim::kDatasetTruthMaxGapS);
  return 0;
}
