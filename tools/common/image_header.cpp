#include "common/image_header.h"

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <string>

#include <fmt/format.h>

#include "common/errors.h"

namespace ratsim {
namespace {

uint32_t Be(const unsigned char* p, int n) {
  uint32_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | p[i];
  return v;
}
uint32_t Le(const unsigned char* p, int n) {
  uint32_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

bool ReadAt(std::ifstream& in, std::streamoff at, unsigned char* buf, std::streamsize n) {
  in.clear();
  in.seekg(at);
  in.read(reinterpret_cast<char*>(buf), n);
  return static_cast<bool>(in);
}

std::optional<cv::Size> Positive(int64_t w, int64_t h) {
  if (w <= 0 || h <= 0 || w > INT32_MAX || h > INT32_MAX) return std::nullopt;
  return cv::Size(static_cast<int>(w), static_cast<int>(h));
}

// JPEG: walk the marker segments to the first start-of-frame (bounded: a corrupt file ends it).
std::optional<cv::Size> Jpeg(std::ifstream& in) {
  std::streamoff at = 2;
  for (int segments = 0; segments < 10000; ++segments) {
    unsigned char m[4];
    if (!ReadAt(in, at, m, 2) || m[0] != 0xFF) return std::nullopt;
    const unsigned char marker = m[1];
    if (marker == 0xFF) {  // fill byte
      ++at;
      continue;
    }
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD8)) {  // no length
      at += 2;
      continue;
    }
    if (!ReadAt(in, at + 2, m, 2)) return std::nullopt;
    const uint32_t length = Be(m, 2);
    if (length < 2) return std::nullopt;
    const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) {
      unsigned char f[5];
      if (!ReadAt(in, at + 4, f, 5)) return std::nullopt;
      return Positive(Be(f + 3, 2), Be(f + 1, 2));
    }
    at += 2 + length;
  }
  return std::nullopt;
}

// PNM: "P1".."P6", then width and height as text, with '#' comments between tokens.
std::optional<cv::Size> Pnm(std::ifstream& in) {
  in.clear();
  in.seekg(2);
  int64_t v[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    int c = in.get();
    for (;;) {
      if (c == '#') {
        while (c != EOF && c != '\n') c = in.get();
      } else if (c != EOF && std::isspace(c)) {
        c = in.get();
      } else {
        break;
      }
    }
    if (c == EOF || !std::isdigit(c)) return std::nullopt;
    for (int digits = 0; c != EOF && std::isdigit(c); c = in.get()) {
      if (++digits > 10) return std::nullopt;
      v[k] = v[k] * 10 + (c - '0');
    }
  }
  return Positive(v[0], v[1]);
}

// TIFF: ImageWidth (256) and ImageLength (257) of the first image file directory.
std::optional<cv::Size> Tiff(std::ifstream& in, bool little) {
  auto get = [&](const unsigned char* p, int n) { return little ? Le(p, n) : Be(p, n); };
  unsigned char b[12];
  if (!ReadAt(in, 4, b, 4)) return std::nullopt;
  const std::streamoff ifd = get(b, 4);
  if (!ReadAt(in, ifd, b, 2)) return std::nullopt;
  const uint32_t entries = get(b, 2);
  int64_t w = 0, h = 0;
  for (uint32_t i = 0; i < entries && i < 4096; ++i) {
    if (!ReadAt(in, ifd + 2 + 12 * static_cast<std::streamoff>(i), b, 12)) return std::nullopt;
    const uint32_t tag = get(b, 2), type = get(b + 2, 2);
    const uint32_t value = type == 3 ? get(b + 8, 2) : type == 4 ? get(b + 8, 4) : 0;
    if (tag == 256) w = value;
    if (tag == 257) h = value;
  }
  return Positive(w, h);
}

std::mutex quiet_mutex;

}  // namespace

std::optional<cv::Size> ReadImageHeaderSize(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  unsigned char h[26] = {};
  in.read(reinterpret_cast<char*>(h), sizeof(h));
  const std::streamsize got = in.gcount();
  if (got >= 24 && Be(h, 4) == 0x89504E47 && Be(h + 12, 4) == 0x49484452) {  // \x89PNG ... IHDR
    return Positive(Be(h + 16, 4), Be(h + 20, 4));
  }
  if (got >= 3 && h[0] == 0xFF && h[1] == 0xD8) return Jpeg(in);
  if (got >= 26 && h[0] == 'B' && h[1] == 'M') {
    const int32_t w = static_cast<int32_t>(Le(h + 18, 4)), hh = static_cast<int32_t>(Le(h + 22, 4));
    return Positive(w, hh < 0 ? -static_cast<int64_t>(hh) : hh);
  }
  if (got >= 3 && h[0] == 'P' && h[1] >= '1' && h[1] <= '6') return Pnm(in);
  if (got >= 8 && ((h[0] == 'I' && h[1] == 'I' && h[2] == 42 && h[3] == 0) ||
                   (h[0] == 'M' && h[1] == 'M' && h[2] == 0 && h[3] == 42))) {
    return Tiff(in, h[0] == 'I');
  }
  return std::nullopt;
}

void CheckImageSize(const std::filesystem::path& file, cv::Size size) {
  if (size.width > kMaxImageSidePx || size.height > kMaxImageSidePx ||
      int64_t{size.width} * size.height > kMaxImagePixels) {
    throw InputError(fmt::format("{}: image is {}x{}, larger than ratsim reads ({} px a side, {} Mpx)",
                                 file.string(), size.width, size.height, kMaxImageSidePx, kMaxImagePixels >> 20));
  }
}

QuietStderr::QuietStderr() {
  quiet_mutex.lock();
  std::fflush(stderr);
  saved_ = dup(2);
  const int null = open("/dev/null", O_WRONLY | O_CLOEXEC);
  if (saved_ >= 0 && null >= 0) dup2(null, 2);
  if (null >= 0) close(null);
}

QuietStderr::~QuietStderr() {
  std::fflush(stderr);
  if (saved_ >= 0) {
    dup2(saved_, 2);
    close(saved_);
  }
  quiet_mutex.unlock();
}

}  // namespace ratsim
