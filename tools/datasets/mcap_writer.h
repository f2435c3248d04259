// An MCAP file writer (https://mcap.dev/spec, major version 0), written to the specification
// without an MCAP library: magic, Header, then Schema, Channel and Message records batched into
// zstd-compressed Chunk records, each followed by its Message Index records; then Data End, the
// summary section (Schema, Channel, Statistics, Chunk Index records), one Summary Offset record
// per group and the Footer, so a reader can seek from the end. Every CRC is computed (chunk
// records, data section, summary).
//
//   McapWriter w("run.mcap");
//   const uint16_t s = w.AddSchema("foxglove.Log", "jsonschema", schema_json);
//   const uint16_t c = w.AddChannel(s, "/events", "json");
//   w.Write(c, log_time_ns, log_time_ns, R"({"message": "lights off"})");
//   w.Close();
//
// Streaming: memory holds one chunk (and its compressed copy) plus one Chunk Index per chunk
// written. Deterministic: the same calls give the same bytes (nothing depends on the clock).
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace ratsim {

struct McapWriterOptions {
  // A chunk is compressed and written once its uncompressed records reach this size (a message
  // larger than it gets a chunk of its own).
  std::size_t chunk_bytes = 4u << 20;
  int zstd_level = 1;  // 1: ~3x faster than the default 3; base64 images compress alike
  std::string profile;  // the Header's profile ("": none, the JSON channels need none)
  std::string library = "ratsim";
};

class McapWriter {
 public:
  // Creates (truncates) the file and writes the magic and the Header. Throws std::runtime_error
  // naming the file when it cannot be created.
  explicit McapWriter(const std::filesystem::path& file, McapWriterOptions options = {});
  // Closes the file if Close() was not called (errors swallowed): a run that failed midway still
  // leaves a readable file.
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Ids are numbered from 1 in the order of the calls. Throws std::invalid_argument when there are
  // too many (65535) or, for a channel, its schema is unknown.
  std::uint16_t AddSchema(const std::string& name, const std::string& encoding, const std::string& data);
  std::uint16_t AddChannel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                           const std::map<std::string, std::string>& metadata = {});
  // One message; log times need not be ordered (chunks and statistics keep the span).
  void Write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
             std::string_view data);
  // Writes the last chunk, the summary and the footer. Throws std::runtime_error naming the file
  // when writing failed (then or earlier).
  void Close();

  std::uint64_t messages() const { return message_count_; }
  std::uint64_t bytes_written() const { return offset_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  struct ChunkIndex {
    std::uint64_t start_ns = 0, end_ns = 0, offset = 0, length = 0;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
    std::uint64_t index_length = 0, compressed = 0, uncompressed = 0;
  };
  void Emit(std::string_view bytes);  // to the file, counted and (before Data End) into the CRC
  void FlushChunk();
  std::uint64_t WriteSummary();

  std::filesystem::path path_;
  McapWriterOptions options_;
  std::FILE* file_ = nullptr;
  void* zstd_ = nullptr;  // ZSTD_CCtx, reused across chunks
  bool failed_ = false, closed_ = false, crc_on_ = true;
  std::uint64_t offset_ = 0;
  std::uint32_t crc_ = 0;  // of the data section, then of the summary

  std::vector<std::string> schemas_, channels_;  // serialized records, index = id - 1
  std::vector<std::uint32_t> sequence_;          // per channel
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  std::uint64_t message_count_ = 0, first_ns_ = 0, last_ns_ = 0;

  // The open chunk.
  std::string chunk_;
  std::string compressed_;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::uint64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  bool chunk_has_messages_ = false;
  std::vector<ChunkIndex> chunks_;
};

}  // namespace ratsim
