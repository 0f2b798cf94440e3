// Reads an MCAP file (mcap_format.hpp) written by McapWriter or by any other conforming writer, and reads as
// much as possible of a damaged one.
//
// Opening checks the leading magic: a file that is not MCAP (or cannot be opened) throws McapError naming the
// file and what was found. Everything else is damage, which never throws: it is collected in errors(), each
// entry naming the byte offset and the record (chunks by their number in the file and their offset), and
// reading goes on as far as the file allows:
//  - The summary (located by the Footer and trailing magic) is used when its CRC and structure are valid. Its
//    chunk index then lets ReadAll() resume at the next chunk after a damaged record. A missing or bad
//    summary (a recorder that crashed, a truncated or corrupted file) is reported, and the file is read by a
//    linear scan from the Header, which stops at the first damaged record structure.
//  - A chunk whose uncompressed CRC does not match is skipped whole ("chunk 3 at offset 1234: CRC mismatch
//  ...").
//  - A truncated chunk (the file ends inside it) yields the complete records of the part that is present
//  (zstd
//    decompresses a prefix); those messages are delivered and the truncation is reported.
//  - DataEnd's data section CRC and the Footer's summary CRC are verified when non-zero.
// Messages are delivered in file order, each exactly once, before the point of any damage that stops the
// scan.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "record/mcap_format.hpp"

namespace locomanip::record {

struct ReaderOptions {
  bool verify_crcs = true;  // chunk, data section and summary CRCs
  bool use_summary = true;  // false: always the linear scan
};

// What ReadAll() saw of each chunk, in file order.
struct ChunkInfo {
  uint64_t number = 0;  // 0-based position among the chunks of the file
  uint64_t offset = 0;  // of the Chunk record
  uint64_t length = 0;  // whole record as present in the file
  std::string compression;
  uint64_t messages = 0;  // delivered from this chunk
  bool crc_checked = false;
  bool ok = true;  // false: skipped (CRC mismatch, decompression error) or truncated
};

class McapReader {
 public:
  // Throws McapError when the file cannot be opened or is not MCAP (wrong leading magic).
  explicit McapReader(const std::string& path, ReaderOptions options = {});
  ~McapReader();
  McapReader(const McapReader&) = delete;
  McapReader& operator=(const McapReader&) = delete;

  // Reads the file once, calling on_message for every readable message in file order (MessageView::data is
  // valid during the call). Damage is added to errors(). Returns the number of messages delivered.
  uint64_t ReadAll(const std::function<void(const MessageView&)>& on_message);

  const std::string& path() const noexcept { return path_; }
  uint64_t file_size() const noexcept { return size_; }
  const Header& header() const noexcept { return header_; }
  // Known after construction when the summary is used, else filled in by ReadAll().
  const std::map<uint16_t, Schema>& schemas() const noexcept { return schemas_; }
  const std::map<uint16_t, Channel>& channels() const noexcept { return channels_; }
  const std::optional<Statistics>& statistics() const noexcept { return statistics_; }
  const std::vector<ChunkIndex>& chunk_indexes() const noexcept { return chunk_indexes_; }
  const std::vector<MetadataIndex>& metadata_indexes() const noexcept { return metadata_indexes_; }
  const std::vector<SummaryOffset>& summary_offsets() const noexcept { return summary_offsets_; }
  // Filled in by ReadAll().
  const std::vector<Metadata>& metadata() const noexcept { return metadata_; }
  const std::vector<ChunkInfo>& chunks() const noexcept { return chunks_; }
  uint64_t message_index_entries() const noexcept { return message_index_entries_; }

  bool summary_used() const noexcept { return summary_used_; }
  const std::string& summary_problem() const noexcept { return summary_problem_; }  // why not used
  const std::vector<std::string>& errors() const noexcept { return errors_; }
  uint64_t crc_errors() const noexcept { return crc_errors_; }
  // True when ReadAll() found the whole structure (DataEnd, summary, footer, magic) and no damage.
  bool intact() const noexcept { return errors_.empty() && reached_data_end_ && summary_used_; }

 private:
  bool ReadAt(uint64_t offset, uint64_t size, std::string* out) const;
  void Error(uint64_t offset, const std::string& what);
  void LoadSummary();
  bool ParseSummary(const std::string& bytes, uint64_t base, uint64_t summary_offset_start);
  // ReadAll's walk over the data section (mcap_reader.cpp): its state, and what a step of it leads to (a
  // record to handle, the next step after a resynchronisation, the end of the walk).
  struct Walk;
  enum class WalkStep : uint8_t { kRecord, kNext, kStop };
  bool Resync(Walk& w, uint64_t at, const std::string& what);
  void ReturnToSkippedChunk(Walk& w);
  WalkStep ReadRecord(Walk& w);
  WalkStep HandleRecord(Walk& w, const std::function<void(const MessageView&)>& on_message);
  void ReadChunk(uint64_t number, uint64_t offset, std::string_view content, bool truncated,
                 const std::function<void(const MessageView&)>& on_message);
  void CheckMessageIndex(uint64_t offset, std::string_view content);
  void VerifyDataSection(uint64_t data_end_offset, std::string_view content);
  bool AddChannel(uint64_t offset, const Channel& c);
  bool AddSchema(uint64_t offset, const Schema& s);

  std::string path_;
  ReaderOptions options_;
  int fd_ = -1;
  uint64_t size_ = 0;
  Header header_;
  uint64_t data_start_ = 0;  // first record after the Header
  bool header_ok_ = false;

  bool summary_used_ = false;
  std::string summary_problem_;
  uint64_t summary_start_ = 0;
  uint64_t data_end_offset_ = 0;  // offset of DataEnd when known from the summary
  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
  std::optional<Statistics> statistics_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::vector<MetadataIndex> metadata_indexes_;
  std::vector<SummaryOffset> summary_offsets_;
  std::vector<Metadata> metadata_;
  std::vector<ChunkInfo> chunks_;

  // The last chunk's uncompressed records and its message offsets, for checking the MessageIndex records
  // after it.
  std::string last_chunk_records_;
  std::map<uint64_t, std::pair<uint16_t, uint64_t>> last_chunk_messages_;  // offset -> (channel, log_time)
  bool last_chunk_valid_ = false;
  uint64_t last_chunk_number_ = 0;
  uint64_t message_index_entries_ = 0;

  std::vector<std::string> errors_;
  uint64_t crc_errors_ = 0;
  bool reached_data_end_ = false;
  bool read_done_ = false;
};

}  // namespace locomanip::record
