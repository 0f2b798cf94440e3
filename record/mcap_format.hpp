// The MCAP container format (https://mcap.dev/spec, major version 0), written from the public specification:
// record opcodes, the record structures this project reads and writes, and their little-endian serialisation.
// The writer (mcap_writer.hpp) and the reader (mcap_reader.hpp) share these definitions.
//
// Serialisation rules (spec "Serialization"): integers little-endian; String and Array/Map are prefixed with
// a uint32 byte length; Chunk.records and Attachment.data with a uint64 length; Message.data is the rest of
// the record. Every record is <opcode u8><content length u64><content>. Readers ignore unknown trailing
// fields.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace locomanip::record {

// 0x89 'M' 'C' 'A' 'P' '0' '\r' '\n': starts and ends every file.
inline constexpr unsigned char kMcapMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};
inline constexpr std::size_t kRecordPrefix = 1 + 8;  // opcode + content length

enum class Op : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};
const char* ToString(Op op) noexcept;  // "Chunk", ..., "unknown"

// A file that is not MCAP, is damaged, or cannot be read/written. what() names the file, the offset and the
// cause.
class McapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using StringMap = std::map<std::string, std::string>;

struct Header {
  std::string profile;
  std::string library;
};
struct Footer {
  uint64_t summary_start = 0;
  uint64_t summary_offset_start = 0;
  uint32_t summary_crc = 0;
};
struct Schema {
  uint16_t id = 0;
  std::string name;
  std::string encoding;
  std::string data;  // bytes
};
struct Channel {
  uint16_t id = 0;
  uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;
  StringMap metadata;
};
// A message as read: `data` points into the reader's buffer and is valid during the callback only.
struct MessageView {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0;
  uint64_t publish_time = 0;
  std::string_view data;
};
struct ChunkHeaderFields {
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  uint64_t uncompressed_size = 0;
  uint32_t uncompressed_crc = 0;
  std::string compression;
  uint64_t records_size = 0;  // length prefix of `records` (compressed size)
};
struct MessageIndexEntry {
  uint64_t log_time;
  uint64_t offset;  // from the start of the uncompressed chunk records
};
struct MessageIndex {
  uint16_t channel_id = 0;
  std::vector<MessageIndexEntry> entries;
};
struct ChunkIndex {
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  uint64_t chunk_start_offset = 0;
  uint64_t chunk_length = 0;  // whole record, opcode and length included
  std::map<uint16_t, uint64_t> message_index_offsets;
  uint64_t message_index_length = 0;
  std::string compression;
  uint64_t compressed_size = 0;
  uint64_t uncompressed_size = 0;
};
struct Statistics {
  uint64_t message_count = 0;
  uint16_t schema_count = 0;
  uint32_t channel_count = 0;
  uint32_t attachment_count = 0;
  uint32_t metadata_count = 0;
  uint32_t chunk_count = 0;
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  std::map<uint16_t, uint64_t> channel_message_counts;
};
struct Metadata {
  std::string name;
  StringMap metadata;
};
struct MetadataIndex {
  uint64_t offset = 0;
  uint64_t length = 0;
  std::string name;
};
struct SummaryOffset {
  Op group_opcode = Op::kSchema;
  uint64_t group_start = 0;
  uint64_t group_length = 0;
};

// Appends little-endian fields to a byte buffer.
class ByteWriter {
 public:
  explicit ByteWriter(std::string* out) : out_(out) {}
  void U8(uint8_t v) { out_->push_back(static_cast<char>(v)); }
  void U16(uint16_t v) { Int(v, 2); }
  void U32(uint32_t v) { Int(v, 4); }
  void U64(uint64_t v) { Int(v, 8); }
  void Raw(std::string_view bytes) { out_->append(bytes.data(), bytes.size()); }
  void Str(std::string_view s) {  // uint32 length prefix
    U32(static_cast<uint32_t>(s.size()));
    Raw(s);
  }
  void Map(const StringMap& m);
  void Map(const std::map<uint16_t, uint64_t>& m);
  std::size_t size() const { return out_->size(); }
  std::string* buffer() { return out_; }

 private:
  void Int(uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out_->push_back(static_cast<char>((v >> (8 * i)) & 0xFFu));
  }
  std::string* out_;
};

// Reads little-endian fields from a bounded buffer. An overrun sets ok() = false and yields zeros / empty
// values, so a parser reads all fields and checks once.
class ByteReader {
 public:
  explicit ByteReader(std::string_view in) : in_(in) {}
  uint8_t U8() { return static_cast<uint8_t>(Int(1)); }
  uint16_t U16() { return static_cast<uint16_t>(Int(2)); }
  uint32_t U32() { return static_cast<uint32_t>(Int(4)); }
  uint64_t U64() { return Int(8); }
  std::string_view Raw(uint64_t n) {
    if (!ok_ || n > in_.size() - pos_) {
      ok_ = false;
      return {};
    }
    std::string_view v = in_.substr(pos_, n);
    pos_ += n;
    return v;
  }
  std::string Str() { return std::string(Raw(U32())); }
  StringMap StrMap();
  std::map<uint16_t, uint64_t> U16U64Map();
  std::string_view Rest() { return Raw(in_.size() - pos_); }
  bool ok() const { return ok_; }
  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return in_.size() - pos_; }

 private:
  uint64_t Int(int bytes) {
    if (!ok_ || in_.size() - pos_ < static_cast<std::size_t>(bytes)) {
      ok_ = false;
      return 0;
    }
    uint64_t v = 0;
    for (int i = 0; i < bytes; ++i)
      v |= static_cast<uint64_t>(static_cast<unsigned char>(in_[pos_ + i])) << (8 * i);
    pos_ += bytes;
    return v;
  }
  std::string_view in_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

// Record bodies (content only, without opcode and length).
std::string Serialize(const Header& r);
std::string Serialize(const Footer& r);
std::string Serialize(const Schema& r);
std::string Serialize(const Channel& r);
std::string Serialize(const MessageView& r);
std::string Serialize(const MessageIndex& r);
std::string Serialize(const ChunkIndex& r);
std::string Serialize(const Statistics& r);
std::string Serialize(const Metadata& r);
std::string Serialize(const MetadataIndex& r);
std::string Serialize(const SummaryOffset& r);
std::string SerializeDataEnd(uint32_t data_section_crc);

// Parsers: false when the content is shorter than the record's fixed fields (a malformed record).
bool Parse(std::string_view content, Header* r);
bool Parse(std::string_view content, Footer* r);
bool Parse(std::string_view content, Schema* r);
bool Parse(std::string_view content, Channel* r);
bool Parse(std::string_view content, MessageView* r);
bool Parse(std::string_view content, ChunkHeaderFields* r, std::string_view* records);
bool Parse(std::string_view content, MessageIndex* r);
bool Parse(std::string_view content, ChunkIndex* r);
bool Parse(std::string_view content, Statistics* r);
bool Parse(std::string_view content, Metadata* r);
bool Parse(std::string_view content, MetadataIndex* r);
bool Parse(std::string_view content, SummaryOffset* r);
bool ParseDataEnd(std::string_view content, uint32_t* data_section_crc);

// Appends <opcode><length><content> to out.
void AppendRecord(std::string* out, Op op, std::string_view content);

}  // namespace locomanip::record
