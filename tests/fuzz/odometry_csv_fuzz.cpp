// Odometry CSV of `replay --odometry`: ReadOdometryCsv.
#include <cstddef>
#include <cstdint>
#include <exception>

#include "datasets/sequence.h"
#include "fuzz_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  static ratsim::fuzz::ScratchFolder scratch("ratsim_fuzz_odometry_csv");
  const ratsim::fs::path file = scratch.Reset() / "odometry.csv";
  ratsim::fuzz::WriteBytes(file, data, size);
  try {
    ratsim::ReadOdometryCsv(file);
  } catch (const std::exception&) {
  }
  return 0;
}
