// MCAP writer → reader: every record type round-trips with its CRCs; truncated, corrupted and foreign files
// give clear errors while everything readable before the damage is still delivered.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "record/crc32.hpp"
#include "record/mcap_reader.hpp"
#include "record/mcap_writer.hpp"

namespace locomanip::record {
namespace {

namespace fs = std::filesystem;

struct Msg {
  uint16_t channel;
  uint32_t seq;
  uint64_t log_time;
  uint64_t publish_time;
  std::string data;
  bool operator==(const Msg&) const = default;
};

class McapTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("mcap_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  // Two schemas, three channels (one without schema), two metadata records, `n` messages of varied sizes.
  std::vector<Msg> WriteSample(const std::string& path, Compression c, std::size_t chunk_size, int n) {
    WriterOptions o;
    o.compression = c;
    o.chunk_size = chunk_size;
    o.profile = "x-locomanip-test";
    o.library = "mcap_test";
    McapWriter w(path, o);
    const uint16_t s1 = w.AddSchema("test.A", "jsonschema", R"({"type":"object"})");
    const uint16_t s2 = w.AddSchema("test.B", "jsonschema", R"({"type":"object","title":"B"})");
    EXPECT_EQ(s1, 1);
    EXPECT_EQ(s2, 2);
    const uint16_t c0 = w.AddChannel(s1, "alpha", "json", {{"kind", "latest"}, {"layout_hash", "0x1"}});
    const uint16_t c1 = w.AddChannel(s2, "beta", "json", {{"kind", "ring"}});
    const uint16_t c2 = w.AddChannel(0, "gamma", "x-raw");
    w.AddMetadata("first", {{"a", "1"}, {"b", "two"}});
    std::vector<Msg> all;
    std::mt19937 rng(7);
    for (int i = 0; i < n; ++i) {
      const uint16_t ch = i % 3 == 0 ? c0 : i % 3 == 1 ? c1 : c2;
      std::string data =
          "{\"i\":" + std::to_string(i) + ",\"pad\":\"" + std::string(rng() % 200, 'x') + "\"}";
      Msg m{ch, static_cast<uint32_t>(i / 3 + 1), 1000 + 10ull * i, 2000 + 10ull * i, data};
      w.WriteMessage(m.channel, m.seq, m.log_time, m.publish_time, m.data);
      all.push_back(m);
      if (i == n / 2) w.AddMetadata("middle", {{"k", std::string("v\0w", 3)}});
    }
    w.Close();
    return all;
  }

  static std::vector<Msg> ReadAllMessages(McapReader& r) {
    std::vector<Msg> out;
    r.ReadAll([&](const MessageView& m) {
      out.push_back({m.channel_id, m.sequence, m.log_time, m.publish_time, std::string(m.data)});
    });
    return out;
  }

  static std::string Slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  static void Spit(const std::string& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  static uint64_t U64At(const std::string& b, std::size_t at) {
    uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(static_cast<unsigned char>(b[at + i])) << (8 * i);
    return v;
  }
  static uint32_t U32At(const std::string& b, std::size_t at) {
    return static_cast<uint32_t>(U64At(b + std::string(4, '\0'), at) & 0xFFFFFFFFu);
  }

  fs::path dir_;
};

TEST_F(McapTest, Crc32MatchesTheStandardCheckValue) {
  EXPECT_EQ(Crc32Of("123456789", 9), 0xCBF43926u);
  Crc32 c;
  c.Update("1234", 4);
  c.Update("56789", 5);
  EXPECT_EQ(c.value(), 0xCBF43926u);
  EXPECT_EQ(Crc32Of("", 0), 0u);
}

TEST_F(McapTest, RoundTripOfEveryRecordTypeWithCrcs) {
  for (Compression comp : {Compression::kZstd, Compression::kNone}) {
    const std::string path = Path(comp == Compression::kZstd ? "zstd.mcap" : "none.mcap");
    const std::vector<Msg> written = WriteSample(path, comp, 4096, 600);
    const std::string bytes = Slurp(path);

    // Magic at both ends; footer, summary and data-section CRCs recomputed here from the bytes.
    ASSERT_GT(bytes.size(), 64u);
    EXPECT_EQ(bytes.substr(0, 8), std::string(reinterpret_cast<const char*>(kMcapMagic), 8));
    EXPECT_EQ(bytes.substr(bytes.size() - 8), std::string(reinterpret_cast<const char*>(kMcapMagic), 8));
    const std::size_t footer = bytes.size() - 8 - 29;
    ASSERT_EQ(static_cast<uint8_t>(bytes[footer]), 0x02);
    const uint64_t summary_start = U64At(bytes, footer + 9);
    const uint64_t summary_offset_start = U64At(bytes, footer + 17);
    const uint32_t summary_crc = U32At(bytes, footer + 25);
    EXPECT_EQ(summary_crc, Crc32Of(bytes.data() + summary_start, footer + 25 - summary_start));
    const std::size_t data_end = summary_start - 13;
    ASSERT_EQ(static_cast<uint8_t>(bytes[data_end]), 0x0F);
    EXPECT_EQ(U32At(bytes, data_end + 9), Crc32Of(bytes.data(), data_end));
    EXPECT_GT(summary_offset_start, summary_start);

    McapReader r(path);
    EXPECT_TRUE(r.summary_used()) << r.summary_problem();
    EXPECT_EQ(r.header().profile, "x-locomanip-test");
    EXPECT_EQ(r.header().library, "mcap_test");
    ASSERT_EQ(r.schemas().size(), 2u);
    EXPECT_EQ(r.schemas().at(2).name, "test.B");
    EXPECT_EQ(r.schemas().at(2).data, R"({"type":"object","title":"B"})");
    ASSERT_EQ(r.channels().size(), 3u);
    EXPECT_EQ(r.channels().at(0).topic, "alpha");
    EXPECT_EQ(r.channels().at(0).metadata.at("layout_hash"), "0x1");
    EXPECT_EQ(r.channels().at(2).schema_id, 0);
    EXPECT_EQ(r.channels().at(2).message_encoding, "x-raw");

    ASSERT_TRUE(r.statistics().has_value());
    const Statistics& st = *r.statistics();
    EXPECT_EQ(st.message_count, written.size());
    EXPECT_EQ(st.schema_count, 2);
    EXPECT_EQ(st.channel_count, 3u);
    EXPECT_EQ(st.metadata_count, 2u);
    EXPECT_EQ(st.chunk_count, r.chunk_indexes().size());
    EXPECT_GT(st.chunk_count, 10u);  // 600 messages of ~100 bytes in 4 KiB chunks
    EXPECT_EQ(st.message_start_time, 1000u);
    EXPECT_EQ(st.message_end_time, 1000u + 10 * 599);
    EXPECT_EQ(st.channel_message_counts.at(0), 200u);
    EXPECT_EQ(st.channel_message_counts.at(1), 200u);
    EXPECT_EQ(st.channel_message_counts.at(2), 200u);
    ASSERT_EQ(r.metadata_indexes().size(), 2u);
    EXPECT_EQ(r.metadata_indexes()[1].name, "middle");
    for (const auto& ci : r.chunk_indexes()) {
      EXPECT_EQ(static_cast<uint8_t>(bytes[ci.chunk_start_offset]), 0x06);
      EXPECT_EQ(ci.compression, comp == Compression::kZstd ? "zstd" : "");
      for (const auto& [ch, off] : ci.message_index_offsets) {
        EXPECT_EQ(static_cast<uint8_t>(bytes[off]), 0x07);
        EXPECT_GE(off, ci.chunk_start_offset + ci.chunk_length);
      }
    }
    for (const auto& mi : r.metadata_indexes()) EXPECT_EQ(static_cast<uint8_t>(bytes[mi.offset]), 0x0C);
    // One SummaryOffset per group, pointing at records of that opcode.
    std::vector<Op> groups;
    for (const auto& so : r.summary_offsets()) {
      groups.push_back(so.group_opcode);
      EXPECT_EQ(static_cast<uint8_t>(bytes[so.group_start]), static_cast<uint8_t>(so.group_opcode));
      EXPECT_LE(so.group_start + so.group_length, summary_offset_start);
    }
    EXPECT_EQ(groups, (std::vector<Op>{Op::kSchema, Op::kChannel, Op::kStatistics, Op::kChunkIndex,
                                       Op::kMetadataIndex}));

    const std::vector<Msg> read = ReadAllMessages(r);
    EXPECT_TRUE(r.errors().empty()) << r.errors().front();
    EXPECT_TRUE(r.intact());
    EXPECT_EQ(read, written);
    EXPECT_EQ(r.message_index_entries(), written.size());
    ASSERT_EQ(r.metadata().size(), 2u);
    EXPECT_EQ(r.metadata()[0].name, "first");
    EXPECT_EQ(r.metadata()[0].metadata.at("b"), "two");
    EXPECT_EQ(r.metadata()[1].metadata.at("k"), std::string("v\0w", 3));
    for (const auto& c : r.chunks()) {
      EXPECT_TRUE(c.crc_checked);
      EXPECT_TRUE(c.ok);
    }

    // The linear scan (no summary) reads the same.
    McapReader linear(path, ReaderOptions{true, false});
    EXPECT_EQ(ReadAllMessages(linear), written);
    EXPECT_EQ(linear.channels().size(), 3u);
    EXPECT_EQ(linear.metadata().size(), 2u);
  }
}

TEST_F(McapTest, EmptyFileIsValid) {
  const std::string path = Path("empty.mcap");
  McapWriter(path).Close();
  McapReader r(path);
  EXPECT_EQ(ReadAllMessages(r).size(), 0u);
  EXPECT_TRUE(r.intact()) << (r.errors().empty() ? r.summary_problem() : r.errors().front());
  EXPECT_EQ(r.statistics()->message_count, 0u);
}

TEST_F(McapTest, TruncatedFileYieldsEveryMessageBeforeTheCutAndSaysSo) {
  for (Compression comp : {Compression::kNone, Compression::kZstd}) {
    const std::string path = Path("full.mcap");
    const std::vector<Msg> written = WriteSample(path, comp, 2048, 300);
    const std::string bytes = Slurp(path);
    // Messages per chunk, and each chunk's end, from the intact file.
    McapReader full(path);
    ASSERT_EQ(ReadAllMessages(full), written);
    std::vector<std::pair<uint64_t, uint64_t>> chunk_end_and_count;  // (end offset, cumulative messages)
    uint64_t cumulative = 0;
    for (const auto& c : full.chunks()) {
      cumulative += c.messages;
      chunk_end_and_count.emplace_back(c.offset + c.length, cumulative);
    }
    std::vector<uint64_t> cuts;
    for (uint64_t cut = 0; cut < bytes.size(); cut += 1 + bytes.size() / 211) cuts.push_back(cut);
    for (const auto& [end, n] : chunk_end_and_count) {
      cuts.push_back(end - 1);
      cuts.push_back(end);
      cuts.push_back(end + 1);
    }
    for (uint64_t cut :
         {uint64_t{7}, uint64_t{8}, uint64_t{9}, uint64_t{bytes.size() - 1}, uint64_t{bytes.size() - 8}})
      cuts.push_back(cut);
    const std::string cut_path = Path("cut.mcap");
    for (uint64_t cut : cuts) {
      if (cut >= bytes.size()) continue;
      SCOPED_TRACE("compression " + std::string(comp == Compression::kZstd ? "zstd" : "none") + ", cut at " +
                   std::to_string(cut) + " of " + std::to_string(bytes.size()));
      Spit(cut_path, bytes.substr(0, cut));
      McapReader r(cut_path);  // a truncated MCAP file is not foreign: no throw
      const std::vector<Msg> read = ReadAllMessages(r);
      ASSERT_FALSE(r.errors().empty());
      EXPECT_FALSE(r.intact());
      bool says_truncated = false;
      for (const auto& e : r.errors())
        says_truncated |=
            e.find("truncated") != std::string::npos || e.find("not closed") != std::string::npos;
      EXPECT_TRUE(says_truncated) << r.errors().front();
      // A prefix of what was written, and at least every message of every chunk that ends before the cut.
      ASSERT_LE(read.size(), written.size());
      EXPECT_TRUE(std::equal(read.begin(), read.end(), written.begin()));
      uint64_t complete = 0;
      for (const auto& [end, n] : chunk_end_and_count)
        if (end <= cut) complete = n;
      EXPECT_GE(read.size(), complete);
      if (cut > bytes.size() - 40) {
        EXPECT_EQ(read.size(), written.size());  // only the summary/footer is damaged
      }
    }
  }
}

TEST_F(McapTest, CorruptedChunkGivesCrcErrorNamingTheChunkAndTheRestIsRead) {
  for (Compression comp : {Compression::kNone, Compression::kZstd}) {
    const std::string path = Path("good.mcap");
    const std::vector<Msg> written = WriteSample(path, comp, 2048, 300);
    McapReader good(path);
    ReadAllMessages(good);
    ASSERT_GT(good.chunks().size(), 4u);
    const ChunkInfo victim = good.chunks()[2];
    std::string bytes = Slurp(path);
    bytes[victim.offset + victim.length / 2 + 20] ^=
        0x5A;  // inside the records (payload), not the chunk header
    const std::string bad_path = Path("bad.mcap");
    Spit(bad_path, bytes);
    McapReader r(bad_path);
    EXPECT_TRUE(r.summary_used());
    const std::vector<Msg> read = ReadAllMessages(r);
    const std::string chunk_name = "chunk 2 at byte " + std::to_string(victim.offset);
    bool named = false;
    for (const auto& e : r.errors()) {
      if (e.find(chunk_name) == std::string::npos) continue;
      named = true;
      if (comp == Compression::kNone) {
        EXPECT_NE(e.find("CRC mismatch"), std::string::npos) << e;
      } else {
        EXPECT_TRUE(e.find("CRC mismatch") != std::string::npos ||
                    e.find("decompression failed") != std::string::npos)
            << e;
      }
    }
    EXPECT_TRUE(named) << (r.errors().empty() ? "no errors" : r.errors().front());
    EXPECT_GE(r.crc_errors(), 1u);  // the chunk's or the zstd frame's, and the data section's
    EXPECT_FALSE(r.intact());
    // Everything outside the damaged chunk is delivered, in order.
    std::vector<Msg> expected(written.begin(), written.end());
    uint64_t before = 0;
    for (std::size_t i = 0; i < 2; ++i) before += good.chunks()[i].messages;
    expected.erase(expected.begin() + static_cast<long>(before),
                   expected.begin() + static_cast<long>(before + victim.messages));
    EXPECT_EQ(read, expected);
  }
}

TEST_F(McapTest, CorruptedRecordLengthResumesAtTheNextIndexedChunk) {
  const std::string path = Path("good.mcap");
  const std::vector<Msg> written = WriteSample(path, Compression::kZstd, 2048, 300);
  McapReader good(path);
  ReadAllMessages(good);
  const ChunkInfo victim = good.chunks()[3];
  std::string bytes = Slurp(path);
  bytes[victim.offset + 1 + 6] = static_cast<char>(0x7F);  // the chunk's record length: absurdly large
  const std::string bad_path = Path("bad.mcap");
  Spit(bad_path, bytes);
  McapReader r(bad_path);
  const std::vector<Msg> read = ReadAllMessages(r);
  ASSERT_FALSE(r.errors().empty());
  // The chunk index knows the true length: every message is still read.
  EXPECT_EQ(read.size(), written.size());
  EXPECT_NE(r.errors().front().find("byte " + std::to_string(victim.offset)), std::string::npos)
      << r.errors().front();
}

TEST_F(McapTest, AnIndexPointingAtARecordThatIsNotAChunkIsGoneBackToOnce) {
  // Found by fuzzing: the walk went back to such an "indexed chunk" forever, its errors growing ~50 MB/s.
  const std::string path = std::string(std::getenv("LOCOMANIP_SOURCE_DIR")) +
                           "/tests/fuzz/corpus/fuzz_mcap_reader/regress-hang-chunk-index-at-channel.mcap";
  ASSERT_TRUE(fs::exists(path)) << path;
  McapReader r(path);
  ReadAllMessages(r);
  EXPECT_FALSE(r.intact());
  EXPECT_LT(r.errors().size(), 20u);
  std::size_t went_back = 0;
  for (const auto& e : r.errors()) went_back += e.find("going back to it") != std::string::npos;
  EXPECT_EQ(went_back, 1u);
}

TEST_F(McapTest, AChunksClaimedSizeCostsNoMemoryUntilDecompressionProducesIt) {
  // Found by fuzzing: the output was sized to the header's claim first, so a 2 KB file cost gigabytes.
  const std::string path = Path("good.mcap");
  WriteSample(path, Compression::kZstd, 1u << 20, 30);  // one chunk
  McapReader good(path);
  ReadAllMessages(good);
  ASSERT_EQ(good.chunks().size(), 1u);
  std::string bytes = Slurp(path);
  // Chunk: opcode, length (8), message start and end time (8 + 8), then uncompressed_size (8): claim 200 MB.
  const std::size_t size_at = good.chunks()[0].offset + 1 + 8 + 16;
  const uint64_t claim = 200ull << 20;
  for (int i = 0; i < 8; ++i) bytes[size_at + i] = static_cast<char>((claim >> (8 * i)) & 0xFF);
  const std::string bad_path = Path("bad.mcap");
  Spit(bad_path, bytes);
  rusage before{};
  ::getrusage(RUSAGE_SELF, &before);
  McapReader r(bad_path);
  EXPECT_TRUE(ReadAllMessages(r).empty());
  rusage after{};
  ::getrusage(RUSAGE_SELF, &after);
  EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 50 * 1024) << "peak RSS grew by " << after.ru_maxrss - before.ru_maxrss
                                                          << " KiB";
  ASSERT_FALSE(r.errors().empty());
  EXPECT_NE(r.errors().front().find("uncompressed_size says 209715200"), std::string::npos) << r.errors().front();
}

TEST_F(McapTest, AHighlyCompressedChunkIsReadWholeAsItsOutputGrows) {
  // 900 KB of one byte compress to a few hundred bytes: zstd takes the whole input in its first call and still
  // holds most of the output, which the reader must keep draining as it grows its buffer.
  const std::string path = Path("dense.mcap");
  WriterOptions o;
  o.compression = Compression::kZstd;
  o.chunk_size = 1u << 20;
  {
    McapWriter w(path, o);
    const uint16_t ch = w.AddChannel(0, "dense", "x-raw");
    w.WriteMessage(ch, 1, 1000, 1000, std::string(900000, 'a'));
    w.Close();
  }
  McapReader r(path);
  const std::vector<Msg> read = ReadAllMessages(r);
  ASSERT_EQ(read.size(), 1u);
  EXPECT_EQ(read[0].data, std::string(900000, 'a'));
  EXPECT_TRUE(r.intact()) << (r.errors().empty() ? "" : r.errors().front());
}

TEST_F(McapTest, CorruptedSummaryFallsBackToLinearScan) {
  const std::string path = Path("good.mcap");
  const std::vector<Msg> written = WriteSample(path, Compression::kZstd, 2048, 300);
  std::string bytes = Slurp(path);
  const uint64_t summary_start = U64At(bytes, bytes.size() - 8 - 29 + 9);
  bytes[summary_start + 30] ^= 0x01;
  const std::string bad_path = Path("bad.mcap");
  Spit(bad_path, bytes);
  McapReader r(bad_path);
  EXPECT_FALSE(r.summary_used());
  EXPECT_NE(r.summary_problem().find("summary CRC mismatch"), std::string::npos) << r.summary_problem();
  EXPECT_EQ(ReadAllMessages(r), written);
  EXPECT_EQ(r.channels().size(), 3u);  // learnt from the data section
  EXPECT_FALSE(r.intact());
  EXPECT_EQ(r.crc_errors(), 1u);
}

TEST_F(McapTest, ForeignFileIsRefusedClearly) {
  const std::string text = Path("notes.txt");
  Spit(text, "hello, this is a text file and not a recording\n");
  try {
    McapReader r(text);
    FAIL() << "a text file was accepted as MCAP";
  } catch (const McapError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("is not an MCAP file"), std::string::npos) << what;
    EXPECT_NE(what.find(text), std::string::npos) << what;
    EXPECT_NE(what.find("68 65 6c 6c 6f"), std::string::npos) << what;  // the bytes found: "hello"
  }
  const std::string almost = Path("almost.mcap");
  Spit(almost, std::string("\x89MCAP1\r\n", 8) + std::string(64, '\0'));  // another major version
  EXPECT_THROW(McapReader{almost}, McapError);
  try {
    McapReader r(Path("does-not-exist.mcap"));
    FAIL();
  } catch (const McapError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos) << e.what();
  }
  EXPECT_THROW(McapReader{dir_.string()}, McapError);
}

}  // namespace
}  // namespace locomanip::record
