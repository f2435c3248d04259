// Recordings (frames.rlog): FrameLogReader, every frame to the end record.
//
// Every record carries CRCs, so almost every blind mutation would stop at the first check. The
// custom mutator repairs the CRCs after each mutation (record lengths as written, clipped to the
// input), so the fuzzer reaches the record parser; an input it saves is a file the reader takes
// as it is.
#include <zlib.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>

#include "fuzz_files.h"
#include "ratsim/sim/frame_log.h"

namespace {

std::uint32_t GetLe32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 |
         std::uint32_t{p[3]} << 24;
}
void PutLe32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint32_t Crc(const std::uint8_t* p, size_t n) {
  return static_cast<std::uint32_t>(crc32(0L, p, static_cast<uInt>(n)));
}

// The layout of docs/simulation.md: 8 bytes magic, 4 version, then records of type (1), length
// (4), CRC of those five (4), payload, CRC of the payload (4).
void RepairCrcs(std::uint8_t* data, size_t size) {
  size_t pos = 12;
  while (pos + 9 <= size) {
    std::uint8_t* head = data + pos;
    PutLe32(head + 5, Crc(head, 5));
    const size_t length = GetLe32(head + 1);
    if (length + 4 > size - pos - 9) return;  // runs past the input: left truncated
    PutLe32(head + 9 + length, Crc(head + 9, length));
    pos += 9 + length + 4;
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
  static ratsim::fuzz::ScratchFolder scratch("ratsim_fuzz_frame_log");
  const std::filesystem::path file = scratch.Reset() / "frames.rlog";
  ratsim::fuzz::WriteBytes(file, data, size);
  try {
    ratsim::sim::FrameLogReader reader(file);
    while (reader.Next()) {
    }
  } catch (const std::exception&) {
  }
  return 0;
}
