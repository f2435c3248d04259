// TUM trajectories (`replay --groundtruth`, groundtruth.txt): ReadTumTrajectory, then the
// interpolation replay does between the samples it accepted.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <vector>

#include "datasets/sequence.h"
#include "fuzz_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  static ratsim::fuzz::ScratchFolder scratch("ratsim_fuzz_tum_trajectory");
  const ratsim::fs::path file = scratch.Reset() / "groundtruth.txt";
  ratsim::fuzz::WriteBytes(file, data, size);
  std::vector<ratsim::PoseStamped> trajectory;
  try {
    trajectory = ratsim::ReadTumTrajectory(file);
  } catch (const std::exception&) {
    return 0;
  }
  const double first = trajectory.front().timestamp_s, last = trajectory.back().timestamp_s;
  for (double t : {first - 1, first, 0.5 * (first + last), last, last + 1}) {
    (void)ratsim::InterpolatePose(trajectory, t, 1.0);
  }
  return 0;
}
