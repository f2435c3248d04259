#include "ratslam/serialization.h"

#include <zlib.h>

#include <algorithm>
#include <limits>

namespace ratslam {

uint32_t Crc32(const void* data, size_t n, uint32_t crc) {
  const auto* p = static_cast<const Bytef*>(data);
  uLong c = crc;
  // zlib takes uInt lengths: feed a huge buffer in pieces.
  while (n > 0) {
    const uInt piece = static_cast<uInt>(std::min<size_t>(n, std::numeric_limits<uInt>::max()));
    c = crc32(c, p, piece);
    p += piece;
    n -= piece;
  }
  return static_cast<uint32_t>(c);
}

void WriteSection(std::ostream& out, const char (&tag)[5], const std::string& payload) {
  std::ostringstream head;
  BinaryWriter w(head);
  w.Tag(tag);
  w.Write<uint64_t>(payload.size());
  const std::string h = head.str();
  const uint32_t crc = Crc32(payload.data(), payload.size(), Crc32(h.data(), h.size()));
  out.write(h.data(), static_cast<std::streamsize>(h.size()));
  out.write(payload.data(), static_cast<std::streamsize>(payload.size()));
  BinaryWriter(out).Write(crc);
}

std::string ReadSection(std::istream& in, const char (&tag)[5], const std::string& what) {
  char head[12];
  in.read(head, sizeof(head));
  if (!in) throw std::runtime_error(what + " truncated before section " + tag);
  if (std::memcmp(head, tag, 4) != 0) {
    throw std::runtime_error(what + " corrupt: expected section " + tag + ", found '" + std::string(head, 4) + "'");
  }
  uint64_t length = 0;
  std::memcpy(&length, head + 4, sizeof(length));
  // Read in bounded steps, so a corrupt length cannot allocate more than the file holds.
  std::string payload;
  constexpr uint64_t kStep = uint64_t{1} << 24;
  while (payload.size() < length) {
    const size_t piece = static_cast<size_t>(std::min<uint64_t>(kStep, length - payload.size()));
    const size_t at = payload.size();
    payload.resize(at + piece);
    in.read(payload.data() + at, static_cast<std::streamsize>(piece));
    if (!in) throw std::runtime_error(what + " truncated in section " + tag);
  }
  uint32_t stored = 0;
  in.read(reinterpret_cast<char*>(&stored), sizeof(stored));
  if (!in) throw std::runtime_error(what + " truncated in section " + tag);
  if (Crc32(payload.data(), payload.size(), Crc32(head, sizeof(head))) != stored) {
    throw std::runtime_error(what + " corrupt: section " + tag + " fails its CRC check");
  }
  return payload;
}

}  // namespace ratslam
