#include "datasets/mcap_writer.h"

#include <algorithm>
#include <stdexcept>

#include <zlib.h>
#include <zstd.h>

namespace ratsim {
namespace {

// Record opcodes (spec "Records").
enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

constexpr char kMagic[] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};

// Little-endian serialization (spec "Serialization").
void U8(std::string* s, std::uint8_t v) { s->push_back(static_cast<char>(v)); }
template <class T>
void Le(std::string* s, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i) s->push_back(static_cast<char>((static_cast<std::uint64_t>(v) >> (8 * i)) & 0xff));
}
void U16(std::string* s, std::uint16_t v) { Le(s, v); }
void U32(std::string* s, std::uint32_t v) { Le(s, v); }
void U64(std::string* s, std::uint64_t v) { Le(s, v); }
void Str(std::string* s, std::string_view v) {
  U32(s, static_cast<std::uint32_t>(v.size()));
  s->append(v.data(), v.size());
}

// <opcode><uint64 content length><content>.
std::string Record(Op op, std::string_view content) {
  std::string r;
  r.reserve(9 + content.size());
  U8(&r, op);
  U64(&r, content.size());
  r.append(content.data(), content.size());
  return r;
}

std::uint32_t Crc(std::uint32_t crc, std::string_view bytes) {
  // zlib's crc32 takes a uInt length: feed large buffers in pieces.
  const auto* p = reinterpret_cast<const Bytef*>(bytes.data());
  std::size_t n = bytes.size();
  while (n > 0) {
    const uInt piece = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    crc = static_cast<std::uint32_t>(crc32(crc, p, piece));
    p += piece;
    n -= piece;
  }
  return crc;
}

template <class K, class V>
std::string MapOf(const std::map<K, V>& m) {
  std::string body;
  for (const auto& [k, v] : m) {
    if constexpr (std::is_same_v<K, std::string>) Str(&body, k); else Le(&body, k);
    if constexpr (std::is_same_v<V, std::string>) Str(&body, v); else Le(&body, v);
  }
  std::string out;
  U32(&out, static_cast<std::uint32_t>(body.size()));
  return out + body;
}

}  // namespace

McapWriter::McapWriter(const std::filesystem::path& file, McapWriterOptions options)
    : path_(file), options_(std::move(options)) {
  if (options_.chunk_bytes == 0) throw std::invalid_argument("mcap chunk size: must be positive");
  file_ = std::fopen(file.string().c_str(), "wb");
  if (!file_) throw std::runtime_error(file.string() + ": cannot create");
  zstd_ = ZSTD_createCCtx();
  if (!zstd_) throw std::runtime_error(file.string() + ": zstd: out of memory");
  Emit(std::string_view(kMagic, sizeof kMagic));
  std::string header;
  Str(&header, options_.profile);
  Str(&header, options_.library);
  Emit(Record(kHeader, header));
}

McapWriter::~McapWriter() {
  try {
    Close();
  } catch (...) {
    // Already reported by an earlier call, or the destructor of a failed run: nothing to add.
  }
  if (file_) std::fclose(file_);  // Close() threw midway
  if (zstd_) ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(zstd_));
}

void McapWriter::Emit(std::string_view bytes) {
  if (failed_) return;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) failed_ = true;
  if (crc_on_) crc_ = Crc(crc_, bytes);
  offset_ += bytes.size();
}

std::uint16_t McapWriter::AddSchema(const std::string& name, const std::string& encoding, const std::string& data) {
  if (schemas_.size() >= 65535) throw std::invalid_argument("mcap: more than 65535 schemas");
  const auto id = static_cast<std::uint16_t>(schemas_.size() + 1);  // 0 means "no schema"
  std::string s;
  U16(&s, id);
  Str(&s, name);
  Str(&s, encoding);
  Str(&s, data);  // uint32 length-prefixed bytes, as a string
  schemas_.push_back(Record(kSchema, s));
  chunk_ += schemas_.back();  // before any channel that names it
  return id;
}

std::uint16_t McapWriter::AddChannel(std::uint16_t schema_id, const std::string& topic,
                                     const std::string& message_encoding,
                                     const std::map<std::string, std::string>& metadata) {
  if (channels_.size() >= 65535) throw std::invalid_argument("mcap: more than 65535 channels");
  if (schema_id > schemas_.size()) throw std::invalid_argument("mcap channel " + topic + ": unknown schema id");
  const auto id = static_cast<std::uint16_t>(channels_.size() + 1);
  std::string c;
  U16(&c, id);
  U16(&c, schema_id);
  Str(&c, topic);
  Str(&c, message_encoding);
  c += MapOf(metadata);
  channels_.push_back(Record(kChannel, c));
  sequence_.push_back(0);
  channel_counts_[id] = 0;
  chunk_ += channels_.back();  // before any message on it
  return id;
}

void McapWriter::Write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                       std::string_view data) {
  if (closed_) throw std::logic_error("mcap: write after close");
  if (channel_id == 0 || channel_id > channels_.size()) throw std::invalid_argument("mcap: unknown channel id");
  chunk_index_[channel_id].emplace_back(log_time_ns, chunk_.size());
  U8(&chunk_, kMessage);
  U64(&chunk_, 2 + 4 + 8 + 8 + data.size());
  U16(&chunk_, channel_id);
  U32(&chunk_, sequence_[channel_id - 1]++);
  U64(&chunk_, log_time_ns);
  U64(&chunk_, publish_time_ns);
  chunk_.append(data.data(), data.size());
  chunk_start_ns_ = chunk_has_messages_ ? std::min(chunk_start_ns_, log_time_ns) : log_time_ns;
  chunk_end_ns_ = chunk_has_messages_ ? std::max(chunk_end_ns_, log_time_ns) : log_time_ns;
  chunk_has_messages_ = true;
  first_ns_ = message_count_ ? std::min(first_ns_, log_time_ns) : log_time_ns;
  last_ns_ = message_count_ ? std::max(last_ns_, log_time_ns) : log_time_ns;
  ++message_count_;
  ++channel_counts_[channel_id];
  if (chunk_.size() >= options_.chunk_bytes) FlushChunk();
}

// The open chunk, compressed, then one Message Index record per channel in it.
void McapWriter::FlushChunk() {
  if (chunk_.empty()) return;
  compressed_.resize(ZSTD_compressBound(chunk_.size()));
  const std::size_t n = ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(zstd_), compressed_.data(), compressed_.size(),
                                          chunk_.data(), chunk_.size(), options_.zstd_level);
  if (ZSTD_isError(n)) throw std::runtime_error(path_.string() + ": zstd: " + ZSTD_getErrorName(n));
  compressed_.resize(n);

  ChunkIndex ix;
  ix.start_ns = chunk_has_messages_ ? chunk_start_ns_ : 0;
  ix.end_ns = chunk_has_messages_ ? chunk_end_ns_ : 0;
  ix.offset = offset_;
  ix.compressed = n;
  ix.uncompressed = chunk_.size();
  std::string head;
  U64(&head, ix.start_ns);
  U64(&head, ix.end_ns);
  U64(&head, ix.uncompressed);
  U32(&head, Crc(0, chunk_));
  Str(&head, "zstd");
  U64(&head, n);
  std::string prefix;
  U8(&prefix, kChunk);
  U64(&prefix, head.size() + n);
  Emit(prefix + head);
  Emit(compressed_);  // not copied into a record: the chunk is the largest buffer
  ix.length = offset_ - ix.offset;

  const std::uint64_t index_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    std::string body;
    U16(&body, channel);
    U32(&body, static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [t, at] : entries) {
      U64(&body, t);
      U64(&body, at);
    }
    ix.index_offsets[channel] = offset_;
    Emit(Record(kMessageIndex, body));
  }
  ix.index_length = offset_ - index_start;
  chunks_.push_back(std::move(ix));
  chunk_.clear();
  chunk_index_.clear();
  chunk_has_messages_ = false;
  if (failed_) throw std::runtime_error(path_.string() + ": write failed");
}

// Returns the offset of the first Summary Offset record.
std::uint64_t McapWriter::WriteSummary() {
  struct Group {
    Op op;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  const auto group = [&](Op op, const std::vector<std::string>& records) {
    if (records.empty()) return;
    const std::uint64_t start = offset_;
    for (const auto& r : records) Emit(r);
    groups.push_back({op, start, offset_ - start});
  };
  group(kSchema, schemas_);
  group(kChannel, channels_);
  std::string st;
  U64(&st, message_count_);
  U16(&st, static_cast<std::uint16_t>(schemas_.size()));
  U32(&st, static_cast<std::uint32_t>(channels_.size()));
  U32(&st, 0);  // attachments
  U32(&st, 0);  // metadata
  U32(&st, static_cast<std::uint32_t>(chunks_.size()));
  U64(&st, message_count_ ? first_ns_ : 0);
  U64(&st, message_count_ ? last_ns_ : 0);
  st += MapOf(channel_counts_);
  group(kStatistics, {Record(kStatistics, st)});
  std::vector<std::string> indexes;
  for (const ChunkIndex& c : chunks_) {
    std::string r;
    U64(&r, c.start_ns);
    U64(&r, c.end_ns);
    U64(&r, c.offset);
    U64(&r, c.length);
    r += MapOf(c.index_offsets);
    U64(&r, c.index_length);
    Str(&r, "zstd");
    U64(&r, c.compressed);
    U64(&r, c.uncompressed);
    indexes.push_back(Record(kChunkIndex, r));
  }
  group(kChunkIndex, indexes);
  const std::uint64_t offsets_start = offset_;
  for (const Group& g : groups) {
    std::string r;
    U8(&r, g.op);
    U64(&r, g.start);
    U64(&r, g.length);
    Emit(Record(kSummaryOffset, r));
  }
  return offsets_start;
}

void McapWriter::Close() {
  if (closed_) return;
  closed_ = true;
  FlushChunk();
  std::string end;
  U32(&end, crc_);  // every byte before this record, the leading magic included
  Emit(Record(kDataEnd, end));
  // The summary CRC runs from the summary's first byte through the footer's offsets.
  crc_ = 0;
  const std::uint64_t summary_start = offset_;
  const std::uint64_t offsets_start = WriteSummary();
  std::string footer;
  U8(&footer, kFooter);
  U64(&footer, 8 + 8 + 4);
  U64(&footer, summary_start);
  U64(&footer, offsets_start);
  Emit(footer);
  std::string tail;
  U32(&tail, crc_);
  crc_on_ = false;
  Emit(tail);
  Emit(std::string_view(kMagic, sizeof kMagic));
  if (std::fclose(file_) != 0) failed_ = true;
  file_ = nullptr;
  if (failed_) throw std::runtime_error(path_.string() + ": write failed");
}

}  // namespace ratsim
