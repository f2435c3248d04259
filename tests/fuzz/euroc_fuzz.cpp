// EuRoC/ASL folders (mav0/cam0/data.csv, mav0/state_groundtruth_estimate0/data.csv, a ratsim
// export's timeline.csv and evaluation.json): ReadEurocFolder over the files the input lays out
// (fuzz_files.h), then the association replay makes.
#include <cstddef>
#include <cstdint>
#include <exception>

#include "datasets/dataset_import.h"
#include "fuzz_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  static ratsim::fuzz::ScratchFolder scratch("ratsim_fuzz_euroc");
  const ratsim::fs::path& folder = scratch.Reset();
  ratsim::fuzz::LayOut(folder, data, size);
  ratsim::DatasetListing listing;
  try {
    listing = ratsim::ReadEurocFolder(folder);
  } catch (const std::exception&) {
    return 0;
  }
  (void)ratsim::AssociateNearest(listing.groundtruth, listing.timestamps_s, ratsim::kDatasetTruthMaxGapS);
  return 0;
}
