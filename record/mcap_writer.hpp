// Writes an MCAP file (mcap_format.hpp) in one pass with bounded memory:
//
//   magic, Header, [Schema, Channel and Metadata records as they are added, outside chunks],
//   Chunk (zstd or uncompressed) + one MessageIndex per channel after it, ..., DataEnd(data section CRC),
//   summary: Schema*, Channel*, Statistics, ChunkIndex*, MetadataIndex*, SummaryOffset* (one per group),
//   Footer(summary CRC), magic.
//
// Schemas and channels are written outside the chunks, so a damaged chunk never hides a channel definition
// from a reader of the chunks after it. Messages accumulate in the open chunk until its uncompressed size
// reaches `chunk_size`; the chunk is then compressed, written and flushed to the kernel, so a recorder killed
// with SIGKILL loses at most the open chunk and the reader recovers every earlier one (linear scan, no
// summary). Memory: the open chunk plus a few dozen bytes per written chunk (its index entry).
//
// CRCs: Chunk.uncompressed_crc over the uncompressed records; DataEnd.data_section_crc over every byte from
// the start of the file (leading magic included) to the DataEnd record; Footer.summary_crc from the first
// summary byte through the Footer's summary_offset_start field. Not thread-safe; set-up style errors throw
// McapError.
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "record/crc32.hpp"
#include "record/mcap_format.hpp"

namespace locomanip::record {

enum class Compression : uint8_t { kNone, kZstd };

struct WriterOptions {
  Compression compression = Compression::kZstd;
  int zstd_level = 3;
  std::size_t chunk_size = 1u << 20;  // uncompressed bytes of records per chunk (the memory bound)
  std::string profile;                // empty: no well-known profile applies (we use json + jsonschema)
  std::string library = "locomanip-record";
};

struct WriterStats {
  uint64_t messages = 0;
  uint64_t chunks = 0;
  uint64_t bytes_written = 0;       // file size so far
  uint64_t uncompressed_bytes = 0;  // chunk records before compression
};

class McapWriter {
 public:
  // Creates (truncates) `path` and writes the magic and the Header. Throws McapError.
  McapWriter(const std::string& path, WriterOptions options = {});
  ~McapWriter();  // closes the file if Close() was not called (errors are swallowed there: call Close())
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Returns the new schema's id (1, 2, ...).
  uint16_t AddSchema(const std::string& name, const std::string& encoding, const std::string& data);
  // schema_id 0: no schema. Returns the new channel's id (0, 1, ...).
  uint16_t AddChannel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                      const StringMap& metadata = {});
  void AddMetadata(const std::string& name, const StringMap& metadata);
  void WriteMessage(uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time,
                    std::string_view data);
  // Writes the open chunk now (e.g. periodically, to bound what a crash can lose in time as well as in size).
  void FlushChunk();
  // Finishes the file: last chunk, DataEnd, summary, summary offsets, Footer, magic. Idempotent.
  void Close();

  const WriterStats& stats() const noexcept { return stats_; }
  const std::string& path() const noexcept { return path_; }

 private:
  void WriteBytes(std::string_view bytes);
  void WriteRecord(Op op, std::string_view content);

  std::string path_;
  WriterOptions options_;
  std::FILE* file_ = nullptr;
  bool closed_ = false;
  uint64_t offset_ = 0;
  Crc32 data_crc_;
  bool in_data_section_ = true;

  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<MetadataIndex> metadata_indexes_;
  std::vector<ChunkIndex> chunk_indexes_;
  Statistics statistics_;

  // The open chunk.
  std::string chunk_records_;
  std::map<uint16_t, MessageIndex> chunk_message_indexes_;
  uint64_t chunk_start_time_ = 0;
  uint64_t chunk_end_time_ = 0;
  uint64_t chunk_messages_ = 0;
  std::string compressed_;
  void* zstd_ctx_ = nullptr;
  WriterStats stats_;
};

}  // namespace locomanip::record
