// Recorded SensorFrame streams: a compact, streaming, versioned file that a FrameLogReader plays
// back as a FrameSource, without the simulator. Every field of every frame comes back bit for bit
// (doubles as their bits, images losslessly). The layout is in docs/simulation.md ("Recording
// format").
//
//   FrameLogWriter log("run.rsf", sim.stream_info(), R"({"scenario": "park_day"})");
//   for (...) log.Write(sim.Next());
//   log.Close();                          // run.rsf.partial -> run.rsf
//
//   FrameLogReader in("run.rsf");
//   while (auto f = in.Next()) { ... }
//
// The writer writes to `<path>.partial` and renames it on Close(), so a crashed run never leaves
// a file that looks complete. Each frame is one length-prefixed, CRC-checked record; neither side
// holds more than one frame in memory.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "ratsim/sim/frame_source.h"
#include "ratsim/sim/sensor_frame.h"
#include "ratsim/sim/world.h"

namespace ratsim::sim {

// A log that cannot be written or read (the message names the file and, for a frame, its
// position in the file counted from 0).
struct FrameLogError : SimError {
  using SimError::SimError;
};

constexpr std::uint32_t kFrameLogVersion = 1;

// How an image's pixels are stored. Every coding is lossless; the reader takes any of them.
enum class ImageCodec : std::uint8_t {
  kRaw = 0,          // pixels row by row, little-endian elements
  kZlib = 1,         // the raw pixels, zlib-compressed
  kPng = 2,          // PNG (8- and 16-bit, 1, 3 or 4 channels; other images fall back to kZlib)
  kPlanesZlib = 3,   // the raw pixels' bytes regrouped by byte position in an element, then zlib
};

// Defaults measured on rendered park and lab frames (docs/simulation.md, "Recording format").
struct FrameLogOptions {
  ImageCodec colour_codec = ImageCodec::kPng;       // images of 8-bit elements (BGR)
  ImageCodec depth_codec = ImageCodec::kPlanesZlib;  // all other images (float depth)
  int zlib_level = 1;
  int png_level = 1;
  int png_strategy = 3;  // zlib's strategy inside PNG: 0 default, 1 filtered, 2 Huffman only, 3 RLE
};

class FrameLogWriter {
 public:
  // Creates `<path>.partial` and writes the header (magic, version, stream info, metadata: any
  // text, by convention a JSON object, stored verbatim). Throws FrameLogError.
  FrameLogWriter(std::filesystem::path path, StreamInfo info, std::string metadata_json,
                 FrameLogOptions options = {});
  // Without Close() (an exception, a crash) the file stays `<path>.partial`.
  ~FrameLogWriter();
  FrameLogWriter(const FrameLogWriter&) = delete;
  FrameLogWriter& operator=(const FrameLogWriter&) = delete;

  // Appends one frame. Its cameras and range sensors must be those of the stream info, in order.
  void Write(const SensorFrame& frame);
  // Writes the end record with the frame count, flushes and renames to `path`. Idempotent.
  void Close();

  std::int64_t frames_written() const { return frames_; }
  std::uint64_t bytes_written() const { return bytes_; }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path partial_path() const;

 private:
  void WriteRecord(char type, const std::vector<std::uint8_t>& payload);

  std::filesystem::path path_;
  StreamInfo info_;
  FrameLogOptions options_;
  std::FILE* file_ = nullptr;
  bool closed_ = false;
  std::int64_t frames_ = 0;
  std::uint64_t bytes_ = 0;
  std::vector<std::uint8_t> payload_;  // reused from frame to frame
};

class FrameLogReader : public FrameSource {
 public:
  // Opens and checks the header. Throws FrameLogError (not a frame log, a newer version,
  // truncated or corrupt header).
  explicit FrameLogReader(std::filesystem::path path);
  ~FrameLogReader() override;
  FrameLogReader(const FrameLogReader&) = delete;
  FrameLogReader& operator=(const FrameLogReader&) = delete;

  const StreamInfo& info() const override { return info_; }
  // The next frame; nullopt after the last one once the end record has been checked. Throws
  // FrameLogError for a truncated file ("truncated after frame N"), a corrupt record (CRC) or a
  // frame count that does not match the end record.
  std::optional<SensorFrame> Next() override;

  const std::string& metadata() const { return metadata_; }
  std::uint32_t version() const { return version_; }
  std::int64_t frames_read() const { return frames_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  // Reads one record into payload_; false at a clean end of file before any byte of it.
  bool ReadRecord(char* type, const std::string& what);
  [[noreturn]] void Fail(const std::string& message) const;
  std::string Truncated() const;

  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  std::uint64_t size_ = 0;  // of the file, bytes: bounds every record length before allocating
  std::uint32_t version_ = 0;
  StreamInfo info_;
  std::string metadata_;
  std::int64_t frames_ = 0;
  bool ended_ = false;
  std::vector<std::uint8_t> payload_;
};

}  // namespace ratsim::sim
