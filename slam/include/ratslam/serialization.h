// Little-endian binary archive for map state. Doubles are stored as their bit patterns, so a
// loaded map continues bit-identically. Files are a sequence of sections, each with its tag,
// length and CRC-32, so a flipped or missing byte is reported (naming the section), never loaded.
#pragma once

#include <cstdint>
#include <cstring>
#include <istream>
#include <sstream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace ratslam {

class BinaryWriter {
 public:
  explicit BinaryWriter(std::ostream& out) : out_(out) {}

  template <class T>
  void Write(const T& value) {
    static_assert(std::is_arithmetic_v<T>, "arithmetic types only");
    out_.write(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  void WriteString(const std::string& s) {
    Write<uint64_t>(s.size());
    out_.write(s.data(), static_cast<std::streamsize>(s.size()));
  }
  template <class T>
  void WriteVector(const std::vector<T>& v) {
    static_assert(std::is_arithmetic_v<T>, "arithmetic types only");
    Write<uint64_t>(v.size());
    out_.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
  }
  void Tag(const char* tag) { out_.write(tag, static_cast<std::streamsize>(std::strlen(tag))); }
  bool ok() const { return static_cast<bool>(out_); }

 private:
  std::ostream& out_;
};

class BinaryReader {
 public:
  explicit BinaryReader(std::istream& in) : in_(in), end_(StreamEnd(in)) {}

  template <class T>
  T Read() {
    static_assert(std::is_arithmetic_v<T>, "arithmetic types only");
    T value{};
    in_.read(reinterpret_cast<char*>(&value), sizeof(T));
    if (!in_) throw std::runtime_error("map state truncated");
    return value;
  }
  template <class T>
  void Read(T& value) { value = Read<T>(); }
  std::string ReadString() {
    const uint64_t n = Count(1);
    std::string s(n, '\0');
    in_.read(s.data(), static_cast<std::streamsize>(n));
    if (!in_) throw std::runtime_error("map state truncated");
    return s;
  }
  template <class T>
  std::vector<T> ReadVector() {
    const uint64_t n = Count(sizeof(T));
    std::vector<T> v(n);
    in_.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
    if (!in_) throw std::runtime_error("map state truncated");
    return v;
  }
  // Reads a length and rejects one that runs past the end of the stream (absurd ones where the
  // stream cannot tell its size), so a corrupt file cannot ask for more memory than it holds.
  uint64_t Count(size_t element_bytes) {
    const uint64_t n = Read<uint64_t>();
    uint64_t left = uint64_t{1} << 34;
    const std::streamoff here = in_.tellg();
    if (end_ >= 0 && here >= 0) left = here <= end_ ? static_cast<uint64_t>(end_ - here) : 0;
    if (n > left / element_bytes) {
      throw std::runtime_error("map state corrupt: a length of " + std::to_string(n) +
                               " runs past the end of the data");
    }
    return n;
  }
  void ExpectTag(const char* tag) {
    std::string got(std::strlen(tag), '\0');
    in_.read(got.data(), static_cast<std::streamsize>(got.size()));
    if (!in_ || got != tag) {
      throw std::runtime_error(std::string("map state corrupt: expected section '") + tag + "'");
    }
  }

 private:
  // Offset of the end of `in` (-1 if it cannot seek); `in` is left where it was.
  static std::streamoff StreamEnd(std::istream& in) {
    const std::streampos here = in.tellg();
    if (here < 0 || !in.seekg(0, std::ios::end)) {
      in.clear();
      return -1;
    }
    const std::streamoff end = in.tellg();
    in.seekg(here);
    return end;
  }

  std::istream& in_;
  std::streamoff end_;
};

// CRC-32 (IEEE 802.3, zlib's) of n bytes, continuing from crc.
uint32_t Crc32(const void* data, size_t n, uint32_t crc = 0);

// Writes one section: 4-byte tag, uint64 payload length, payload, uint32 CRC-32 of all three.
void WriteSection(std::ostream& out, const char (&tag)[5], const std::string& payload);

// Reads the section that must come next and returns its payload. Throws std::runtime_error
// naming `what` and the section when it is missing, truncated, of another tag or fails its CRC.
std::string ReadSection(std::istream& in, const char (&tag)[5], const std::string& what);

// Fills a section's payload through a BinaryWriter.
class SectionBuilder {
 public:
  BinaryWriter& writer() { return writer_; }
  std::string payload() const { return buffer_.str(); }

 private:
  std::ostringstream buffer_;
  BinaryWriter writer_{buffer_};
};

// Parses a section's payload through a BinaryReader; Done() rejects bytes left over.
class SectionParser {
 public:
  SectionParser(std::string payload, const char (&tag)[5]) : buffer_(std::move(payload)), tag_(tag) {}
  BinaryReader& reader() { return reader_; }
  void Done() {
    if (buffer_.peek() != std::char_traits<char>::eof()) {
      throw std::runtime_error(std::string("map state corrupt: section ") + tag_ + " has bytes left over");
    }
  }

 private:
  std::istringstream buffer_;
  const char* tag_;
  BinaryReader reader_{buffer_};
};

}  // namespace ratslam
