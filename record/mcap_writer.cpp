#include "record/mcap_writer.hpp"

#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace locomanip::record {

McapWriter::McapWriter(const std::string& path, WriterOptions options)
    : path_(path), options_(std::move(options)) {
  if (options_.chunk_size == 0) options_.chunk_size = 1;
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) throw McapError("cannot create MCAP file " + path + ": " + std::strerror(errno));
  if (options_.compression == Compression::kZstd) {
    ZSTD_CCtx* ctx = ZSTD_createCCtx();
    if (ctx == nullptr) throw McapError("cannot create a zstd compression context for " + path);
    ZSTD_CCtx_setParameter(ctx, ZSTD_c_compressionLevel, options_.zstd_level);
    ZSTD_CCtx_setParameter(ctx, ZSTD_c_checksumFlag, 1);  // the frame's own checksum, besides the chunk CRC
    zstd_ctx_ = ctx;
  }
  WriteBytes(std::string_view(reinterpret_cast<const char*>(kMcapMagic), sizeof(kMcapMagic)));
  WriteRecord(Op::kHeader, Serialize(Header{options_.profile, options_.library}));
  chunk_records_.reserve(options_.chunk_size + 4096);
}

McapWriter::~McapWriter() {
  try {
    Close();
  } catch (
      const McapError&) {  // nothing more can be done in a destructor; Close() reports to callers that ask
  }
  if (file_ != nullptr) std::fclose(file_);
  if (zstd_ctx_ != nullptr) ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(zstd_ctx_));
}

void McapWriter::WriteBytes(std::string_view bytes) {
  if (bytes.empty()) return;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    throw McapError("cannot write MCAP file " + path_ + " at offset " + std::to_string(offset_) + ": " +
                    std::strerror(errno));
  if (in_data_section_) data_crc_.Update(bytes.data(), bytes.size());
  offset_ += bytes.size();
  stats_.bytes_written = offset_;
}

void McapWriter::WriteRecord(Op op, std::string_view content) {
  std::string prefix;
  ByteWriter w(&prefix);
  w.U8(static_cast<uint8_t>(op));
  w.U64(content.size());
  WriteBytes(prefix);
  WriteBytes(content);
}

uint16_t McapWriter::AddSchema(const std::string& name, const std::string& encoding,
                               const std::string& data) {
  if (closed_) throw McapError("AddSchema on closed MCAP file " + path_);
  if (schemas_.size() >= 0xFFFEu) throw McapError("too many schemas in " + path_);
  Schema s{static_cast<uint16_t>(schemas_.size() + 1), name, encoding, data};
  WriteRecord(Op::kSchema, Serialize(s));
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

uint16_t McapWriter::AddChannel(uint16_t schema_id, const std::string& topic,
                                const std::string& message_encoding, const StringMap& metadata) {
  if (closed_) throw McapError("AddChannel on closed MCAP file " + path_);
  if (channels_.size() >= 0xFFFFu) throw McapError("too many channels in " + path_);
  if (schema_id > schemas_.size()) throw McapError("AddChannel(" + topic + "): unknown schema id");
  Channel c{static_cast<uint16_t>(channels_.size()), schema_id, topic, message_encoding, metadata};
  WriteRecord(Op::kChannel, Serialize(c));
  channels_.push_back(std::move(c));
  return channels_.back().id;
}

void McapWriter::AddMetadata(const std::string& name, const StringMap& metadata) {
  if (closed_) throw McapError("AddMetadata on closed MCAP file " + path_);
  const std::string content = Serialize(Metadata{name, metadata});
  metadata_indexes_.push_back(MetadataIndex{offset_, kRecordPrefix + content.size(), name});
  WriteRecord(Op::kMetadata, content);
  ++statistics_.metadata_count;
}

void McapWriter::WriteMessage(uint16_t channel_id, uint32_t sequence, uint64_t log_time,
                              uint64_t publish_time, std::string_view data) {
  if (closed_) throw McapError("WriteMessage on closed MCAP file " + path_);
  if (channel_id >= channels_.size())
    throw McapError("WriteMessage: channel id " + std::to_string(channel_id) + " was never added to " +
                    path_);
  MessageIndex& index = chunk_message_indexes_[channel_id];
  index.channel_id = channel_id;
  index.entries.push_back({log_time, chunk_records_.size()});
  AppendRecord(&chunk_records_, Op::kMessage,
               Serialize(MessageView{channel_id, sequence, log_time, publish_time, data}));
  if (chunk_messages_ == 0) {
    chunk_start_time_ = chunk_end_time_ = log_time;
  } else {
    chunk_start_time_ = std::min(chunk_start_time_, log_time);
    chunk_end_time_ = std::max(chunk_end_time_, log_time);
  }
  ++chunk_messages_;
  if (statistics_.message_count == 0) {
    statistics_.message_start_time = statistics_.message_end_time = log_time;
  } else {
    statistics_.message_start_time = std::min(statistics_.message_start_time, log_time);
    statistics_.message_end_time = std::max(statistics_.message_end_time, log_time);
  }
  ++statistics_.message_count;
  ++statistics_.channel_message_counts[channel_id];
  ++stats_.messages;
  if (chunk_records_.size() >= options_.chunk_size) FlushChunk();
}

void McapWriter::FlushChunk() {
  if (closed_ || chunk_records_.empty()) return;
  ChunkHeaderFields h;
  h.message_start_time = chunk_start_time_;
  h.message_end_time = chunk_end_time_;
  h.uncompressed_size = chunk_records_.size();
  h.uncompressed_crc = Crc32Of(chunk_records_.data(), chunk_records_.size());
  std::string_view records = chunk_records_;
  if (options_.compression == Compression::kZstd) {
    h.compression = "zstd";
    compressed_.resize(ZSTD_compressBound(chunk_records_.size()));
    const std::size_t n = ZSTD_compress2(static_cast<ZSTD_CCtx*>(zstd_ctx_), compressed_.data(),
                                         compressed_.size(), chunk_records_.data(), chunk_records_.size());
    if (ZSTD_isError(n))
      throw McapError("zstd compression failed for " + path_ + ": " + ZSTD_getErrorName(n));
    compressed_.resize(n);
    records = compressed_;
  }
  std::string content;
  ByteWriter w(&content);
  w.U64(h.message_start_time);
  w.U64(h.message_end_time);
  w.U64(h.uncompressed_size);
  w.U32(h.uncompressed_crc);
  w.Str(h.compression);
  w.U64(records.size());
  w.Raw(records);

  ChunkIndex ci;
  ci.message_start_time = h.message_start_time;
  ci.message_end_time = h.message_end_time;
  ci.chunk_start_offset = offset_;
  ci.chunk_length = kRecordPrefix + content.size();
  ci.compression = h.compression;
  ci.compressed_size = records.size();
  ci.uncompressed_size = h.uncompressed_size;
  WriteRecord(Op::kChunk, content);
  const uint64_t index_start = offset_;
  for (const auto& [id, index] : chunk_message_indexes_) {
    ci.message_index_offsets[id] = offset_;
    WriteRecord(Op::kMessageIndex, Serialize(index));
  }
  ci.message_index_length = offset_ - index_start;
  chunk_indexes_.push_back(std::move(ci));
  ++statistics_.chunk_count;
  ++stats_.chunks;
  stats_.uncompressed_bytes += chunk_records_.size();

  chunk_records_.clear();
  chunk_message_indexes_.clear();
  chunk_messages_ = 0;
  if (std::fflush(file_) != 0)
    throw McapError("cannot write MCAP file " + path_ + ": " + std::strerror(errno));
}

void McapWriter::Close() {
  if (closed_) return;
  FlushChunk();
  closed_ = true;
  in_data_section_ = false;
  WriteRecord(Op::kDataEnd, SerializeDataEnd(data_crc_.value()));

  // Summary section, grouped by opcode; each group is indexed by a SummaryOffset record.
  const uint64_t summary_start = offset_;
  std::string summary;
  std::vector<SummaryOffset> groups;
  auto group = [&](Op op, auto&& records) {
    const std::size_t begin = summary.size();
    for (const auto& r : records) AppendRecord(&summary, op, Serialize(r));
    if (summary.size() > begin) groups.push_back({op, summary_start + begin, summary.size() - begin});
  };
  group(Op::kSchema, schemas_);
  group(Op::kChannel, channels_);
  statistics_.schema_count = static_cast<uint16_t>(schemas_.size());
  statistics_.channel_count = static_cast<uint32_t>(channels_.size());
  group(Op::kStatistics, std::vector<Statistics>{statistics_});
  group(Op::kChunkIndex, chunk_indexes_);
  group(Op::kMetadataIndex, metadata_indexes_);
  const uint64_t summary_offset_start = summary_start + summary.size();
  for (const auto& g : groups) AppendRecord(&summary, Op::kSummaryOffset, Serialize(g));

  // Footer: the CRC covers the summary, the summary offsets and the footer up to summary_offset_start.
  std::string footer_head;
  ByteWriter fw(&footer_head);
  fw.U8(static_cast<uint8_t>(Op::kFooter));
  fw.U64(8 + 8 + 4);
  fw.U64(summary_start);
  fw.U64(summary_offset_start);
  Crc32 crc;
  crc.Update(summary.data(), summary.size());
  crc.Update(footer_head.data(), footer_head.size());
  fw.U32(crc.value());
  WriteBytes(summary);
  WriteBytes(footer_head);
  WriteBytes(std::string_view(reinterpret_cast<const char*>(kMcapMagic), sizeof(kMcapMagic)));
  if (std::fflush(file_) != 0 || std::fclose(file_) != 0) {
    file_ = nullptr;
    throw McapError("cannot finish MCAP file " + path_ + ": " + std::strerror(errno));
  }
  file_ = nullptr;
}

}  // namespace locomanip::record
