#include "datasets/mcap_writer.h"

#include <gtest/gtest.h>

#include <map>

#include <nlohmann/json.hpp>
#include <zlib.h>
#include <zstd.h>

#include "datasets/dataset_export.h"
#include "datasets/mcap_streams.h"
#include "dataset_test_source.h"
#include "test_util.h"

namespace ratsim {
namespace {

using testing::ReadFile;
using testing::ScratchDir;

const std::string kMagic("\x89MCAP0\r\n", 8);

std::uint64_t Le(const std::string& s, std::size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = v << 8 | static_cast<unsigned char>(s.at(at + i));
  return v;
}
std::uint32_t Crc(const std::string& s, std::size_t from, std::size_t to) {
  return static_cast<std::uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(s.data() + from), to - from));
}

struct Rec {
  int op = 0;
  std::size_t at = 0, content = 0, length = 0;  // record start, content start, content length
};
// The records of a byte range (a file's sections or a chunk's records).
std::vector<Rec> Records(const std::string& s, std::size_t from, std::size_t to) {
  std::vector<Rec> out;
  while (from < to) {
    Rec r{static_cast<unsigned char>(s[from]), from, from + 9, Le(s, from + 1, 8)};
    out.push_back(r);
    from = r.content + r.length;
  }
  EXPECT_EQ(from, to);
  return out;
}

// A file with two channels, small chunks so there are several.
std::string WriteSample(const std::filesystem::path& file, std::size_t chunk_bytes = 64) {
  McapWriterOptions o;
  o.chunk_bytes = chunk_bytes;
  McapWriter w(file, o);
  const auto s = w.AddSchema("test.Thing", "jsonschema", R"({"type":"object"})");
  const auto a = w.AddChannel(s, "/a", "json");
  const auto b = w.AddChannel(s, "/b", "json", {{"k", "v"}});
  for (int i = 0; i < 20; ++i) {
    w.Write(a, 1000 + i, 1000 + i, R"({"i":)" + std::to_string(i) + "}");
    if (i % 3 == 0) w.Write(b, 1000 + i, 1000 + i, "{}");
  }
  EXPECT_EQ(w.messages(), 27u);
  w.Close();
  return ReadFile(file);
}

TEST(McapWriter, MagicAtBothEndsAndTheFooterFindsTheSummary) {
  ScratchDir dir;
  const std::string f = WriteSample(dir / "t.mcap");
  ASSERT_GT(f.size(), 2 * kMagic.size() + 29);
  EXPECT_EQ(f.substr(0, 8), kMagic);
  EXPECT_EQ(f.substr(f.size() - 8), kMagic);
  const std::size_t footer = f.size() - 8 - 29;
  ASSERT_EQ(f[footer], '\x02');
  EXPECT_EQ(Le(f, footer + 1, 8), 20u);
  const std::size_t summary = Le(f, footer + 9, 8), offsets = Le(f, footer + 17, 8);
  EXPECT_EQ(Crc(f, summary, footer + 25), Le(f, footer + 25, 4));  // through summary_offset_start
  // The summary: schemas, channels, statistics, chunk indexes, then one offset per group.
  std::vector<int> ops;
  for (const Rec& r : Records(f, summary, footer)) ops.push_back(r.op);
  const std::vector<int> want_head = {0x03, 0x04, 0x04, 0x0B};
  ASSERT_GT(ops.size(), want_head.size());
  EXPECT_EQ(std::vector<int>(ops.begin(), ops.begin() + 4), want_head);
  const Rec stats = Records(f, summary, footer)[3];
  EXPECT_EQ(Le(f, stats.content, 8), 27u);       // messages
  const std::size_t chunks = Le(f, stats.content + 22, 4);
  EXPECT_GT(chunks, 2u);
  for (std::size_t i = 0; i < chunks; ++i) EXPECT_EQ(ops[4 + i], 0x08);
  const auto groups = Records(f, offsets, footer);
  ASSERT_EQ(groups.size(), 4u);
  for (const Rec& g : groups) {
    EXPECT_EQ(g.op, 0x0E);
    const std::size_t start = Le(f, g.content + 1, 8);
    EXPECT_EQ(static_cast<unsigned char>(f[start]), static_cast<unsigned char>(f[g.content]));  // group's opcode
  }
}

TEST(McapWriter, ChunksDecompressToTheirSizeAndCrcAndIndexesPointAtMessages) {
  ScratchDir dir;
  const std::string f = WriteSample(dir / "t.mcap");
  const auto top = Records(f, 8, f.size() - 8);
  ASSERT_EQ(top.front().op, 0x01);
  int chunks = 0, indexed = 0;
  std::string last_chunk;
  std::size_t data_end = 0;
  for (const Rec& r : top) {
    if (r.op == 0x0F) {
      data_end = r.at;
      EXPECT_EQ(Le(f, r.content, 4), Crc(f, 0, r.at));  // data section CRC, leading magic included
      break;
    }
    if (r.op == 0x06) {
      ++chunks;
      const std::size_t size = Le(f, r.content + 16, 8);
      const std::uint32_t crc = Le(f, r.content + 24, 4);
      ASSERT_EQ(f.substr(r.content + 28, 8), std::string("\x04\0\0\0zstd", 8));
      const std::size_t n = Le(f, r.content + 36, 8);
      last_chunk.assign(size, '\0');
      ASSERT_EQ(ZSTD_decompress(last_chunk.data(), size, f.data() + r.content + 44, n), size);
      EXPECT_EQ(Crc(last_chunk, 0, size), crc);
      Records(last_chunk, 0, size);  // whole records only
    }
    if (r.op == 0x07) {
      const std::size_t entries = Le(f, r.content + 2, 4) / 16;
      for (std::size_t e = 0; e < entries; ++e) {
        const std::size_t offset = Le(f, r.content + 6 + 16 * e + 8, 8);
        EXPECT_EQ(last_chunk.at(offset), '\x05');
        EXPECT_EQ(Le(last_chunk, offset + 9, 2), Le(f, r.content, 2));  // the index's channel
        EXPECT_EQ(Le(last_chunk, offset + 9 + 6, 8), Le(f, r.content + 6 + 16 * e, 8));  // log time
        ++indexed;
      }
    }
  }
  EXPECT_GT(chunks, 2);
  EXPECT_EQ(indexed, 27);
  EXPECT_GT(data_end, 0u);
}

TEST(McapWriter, SameMessagesSameBytes) {
  ScratchDir dir;
  EXPECT_EQ(WriteSample(dir / "a.mcap"), WriteSample(dir / "b.mcap"));
  EXPECT_NE(WriteSample(dir / "a.mcap", 64), WriteSample(dir / "c.mcap", 1 << 20));  // chunking shows
}

TEST(McapWriter, UnknownIdsAndUnwritableFilesAreErrors) {
  ScratchDir dir;
  EXPECT_THROW(McapWriter(dir / "missing" / "x.mcap"), std::runtime_error);
  McapWriter w(dir / "x.mcap");
  EXPECT_THROW(w.AddChannel(3, "/x", "json"), std::invalid_argument);
  EXPECT_THROW(w.Write(1, 0, 0, "{}"), std::invalid_argument);
}

TEST(McapStreams, JsonPieces) {
  EXPECT_EQ(mcap::Base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(mcap::Base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(mcap::Base64("foob"), "Zm9vYg==");
  EXPECT_EQ(mcap::Time(12000000005), R"({"sec":12,"nsec":5})");
  EXPECT_EQ(JsonNumberText(NAN), "null");
  EXPECT_EQ(JsonNumberText(-0.0), "0");
  const auto schema = nlohmann::json::parse(mcap::Schema("foxglove.CompressedImage"));
  EXPECT_EQ(schema["title"], "foxglove.CompressedImage");
  EXPECT_EQ(schema["properties"]["data"]["contentEncoding"], "base64");
  EXPECT_THROW(mcap::Schema("foxglove.Nothing"), std::invalid_argument);
}

// The export of the hand-made stream: one channel per sensor topic with a message per frame
// (images only where the camera delivered), every message JSON with the schema's fields.
TEST(McapStreams, ExportWritesEveryTopic) {
  ScratchDir dir;
  testing::TestSource source;
  ExportOptions o;
  o.format = DatasetFormat::kMcap;
  o.out = dir / "out";
  const ExportResult r = ExportDataset(source, o);
  const std::string f = ReadFile(dir / "out" / "data.mcap");
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "README.md"));
  EXPECT_EQ(f.substr(f.size() - 8), kMagic);
  std::map<std::string, int> per_topic;
  std::map<std::uint64_t, std::string> topic_of;
  for (const Rec& rec : Records(f, 8, f.size() - 8)) {
    if (rec.op != 0x06) continue;
    std::string chunk(Le(f, rec.content + 16, 8), '\0');
    ZSTD_decompress(chunk.data(), chunk.size(), f.data() + rec.content + 44, Le(f, rec.content + 36, 8));
    for (const Rec& m : Records(chunk, 0, chunk.size())) {
      if (m.op == 0x04) topic_of[Le(chunk, m.content, 2)] = chunk.substr(m.content + 8, Le(chunk, m.content + 4, 4));
      if (m.op != 0x05) continue;
      const std::string topic = topic_of.at(Le(chunk, m.content, 2));
      const auto j = nlohmann::json::parse(chunk.substr(m.content + 22, m.length - 22));
      if (topic == "/tf") {
        EXPECT_EQ(j["transforms"][0]["child_frame_id"], "base_link");
      }
      if (topic == "/rgbd/image") {
        EXPECT_EQ(j["format"], "png");
      }
      ++per_topic[topic];
    }
  }
  EXPECT_EQ(per_topic["/tf"], r.frames);
  EXPECT_EQ(per_topic["/truth/pose"], r.frames);
  EXPECT_EQ(per_topic["/rgbd/image"], r.images.at("rgbd"));
  EXPECT_LT(per_topic["/rgbd/image"], r.frames);  // a dropped frame has none
  EXPECT_EQ(per_topic["/imu"], r.imu_samples);
  EXPECT_GT(per_topic["/events"], 0);
}

}  // namespace
}  // namespace ratsim
