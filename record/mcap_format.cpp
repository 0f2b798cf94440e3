#include "record/mcap_format.hpp"

namespace locomanip::record {

const char* ToString(Op op) noexcept {
  switch (op) {
    case Op::kHeader:
      return "Header";
    case Op::kFooter:
      return "Footer";
    case Op::kSchema:
      return "Schema";
    case Op::kChannel:
      return "Channel";
    case Op::kMessage:
      return "Message";
    case Op::kChunk:
      return "Chunk";
    case Op::kMessageIndex:
      return "MessageIndex";
    case Op::kChunkIndex:
      return "ChunkIndex";
    case Op::kAttachment:
      return "Attachment";
    case Op::kAttachmentIndex:
      return "AttachmentIndex";
    case Op::kStatistics:
      return "Statistics";
    case Op::kMetadata:
      return "Metadata";
    case Op::kMetadataIndex:
      return "MetadataIndex";
    case Op::kSummaryOffset:
      return "SummaryOffset";
    case Op::kDataEnd:
      return "DataEnd";
  }
  return "unknown";
}

void ByteWriter::Map(const StringMap& m) {
  std::string body;
  ByteWriter w(&body);
  for (const auto& [k, v] : m) {
    w.Str(k);
    w.Str(v);
  }
  Str(body);
}

void ByteWriter::Map(const std::map<uint16_t, uint64_t>& m) {
  U32(static_cast<uint32_t>(m.size() * 10));
  for (const auto& [k, v] : m) {
    U16(k);
    U64(v);
  }
}

StringMap ByteReader::StrMap() {
  StringMap m;
  ByteReader body(Raw(U32()));
  while (ok_ && body.ok() && body.remaining() > 0) {
    std::string k = body.Str();
    std::string v = body.Str();
    if (body.ok()) m.emplace(std::move(k), std::move(v));
  }
  if (!body.ok()) ok_ = false;
  return m;
}

std::map<uint16_t, uint64_t> ByteReader::U16U64Map() {
  std::map<uint16_t, uint64_t> m;
  ByteReader body(Raw(U32()));
  while (ok_ && body.ok() && body.remaining() > 0) {
    const uint16_t k = body.U16();
    const uint64_t v = body.U64();
    if (body.ok()) m[k] = v;
  }
  if (!body.ok()) ok_ = false;
  return m;
}

std::string Serialize(const Header& r) {
  std::string s;
  ByteWriter w(&s);
  w.Str(r.profile);
  w.Str(r.library);
  return s;
}
std::string Serialize(const Footer& r) {
  std::string s;
  ByteWriter w(&s);
  w.U64(r.summary_start);
  w.U64(r.summary_offset_start);
  w.U32(r.summary_crc);
  return s;
}
std::string Serialize(const Schema& r) {
  std::string s;
  ByteWriter w(&s);
  w.U16(r.id);
  w.Str(r.name);
  w.Str(r.encoding);
  w.Str(r.data);
  return s;
}
std::string Serialize(const Channel& r) {
  std::string s;
  ByteWriter w(&s);
  w.U16(r.id);
  w.U16(r.schema_id);
  w.Str(r.topic);
  w.Str(r.message_encoding);
  w.Map(r.metadata);
  return s;
}
std::string Serialize(const MessageView& r) {
  std::string s;
  ByteWriter w(&s);
  w.U16(r.channel_id);
  w.U32(r.sequence);
  w.U64(r.log_time);
  w.U64(r.publish_time);
  w.Raw(r.data);
  return s;
}
std::string Serialize(const MessageIndex& r) {
  std::string s;
  ByteWriter w(&s);
  w.U16(r.channel_id);
  w.U32(static_cast<uint32_t>(r.entries.size() * 16));
  for (const auto& e : r.entries) {
    w.U64(e.log_time);
    w.U64(e.offset);
  }
  return s;
}
std::string Serialize(const ChunkIndex& r) {
  std::string s;
  ByteWriter w(&s);
  w.U64(r.message_start_time);
  w.U64(r.message_end_time);
  w.U64(r.chunk_start_offset);
  w.U64(r.chunk_length);
  w.Map(r.message_index_offsets);
  w.U64(r.message_index_length);
  w.Str(r.compression);
  w.U64(r.compressed_size);
  w.U64(r.uncompressed_size);
  return s;
}
std::string Serialize(const Statistics& r) {
  std::string s;
  ByteWriter w(&s);
  w.U64(r.message_count);
  w.U16(r.schema_count);
  w.U32(r.channel_count);
  w.U32(r.attachment_count);
  w.U32(r.metadata_count);
  w.U32(r.chunk_count);
  w.U64(r.message_start_time);
  w.U64(r.message_end_time);
  w.Map(r.channel_message_counts);
  return s;
}
std::string Serialize(const Metadata& r) {
  std::string s;
  ByteWriter w(&s);
  w.Str(r.name);
  w.Map(r.metadata);
  return s;
}
std::string Serialize(const MetadataIndex& r) {
  std::string s;
  ByteWriter w(&s);
  w.U64(r.offset);
  w.U64(r.length);
  w.Str(r.name);
  return s;
}
std::string Serialize(const SummaryOffset& r) {
  std::string s;
  ByteWriter w(&s);
  w.U8(static_cast<uint8_t>(r.group_opcode));
  w.U64(r.group_start);
  w.U64(r.group_length);
  return s;
}
std::string SerializeDataEnd(uint32_t crc) {
  std::string s;
  ByteWriter(&s).U32(crc);
  return s;
}

bool Parse(std::string_view c, Header* r) {
  ByteReader in(c);
  r->profile = in.Str();
  r->library = in.Str();
  return in.ok();
}
bool Parse(std::string_view c, Footer* r) {
  ByteReader in(c);
  r->summary_start = in.U64();
  r->summary_offset_start = in.U64();
  r->summary_crc = in.U32();
  return in.ok();
}
bool Parse(std::string_view c, Schema* r) {
  ByteReader in(c);
  r->id = in.U16();
  r->name = in.Str();
  r->encoding = in.Str();
  r->data = in.Str();
  return in.ok();
}
bool Parse(std::string_view c, Channel* r) {
  ByteReader in(c);
  r->id = in.U16();
  r->schema_id = in.U16();
  r->topic = in.Str();
  r->message_encoding = in.Str();
  r->metadata = in.StrMap();
  return in.ok();
}
bool Parse(std::string_view c, MessageView* r) {
  ByteReader in(c);
  r->channel_id = in.U16();
  r->sequence = in.U32();
  r->log_time = in.U64();
  r->publish_time = in.U64();
  r->data = in.Rest();
  return in.ok();
}
bool Parse(std::string_view c, ChunkHeaderFields* r, std::string_view* records) {
  ByteReader in(c);
  r->message_start_time = in.U64();
  r->message_end_time = in.U64();
  r->uncompressed_size = in.U64();
  r->uncompressed_crc = in.U32();
  r->compression = in.Str();
  r->records_size = in.U64();
  if (!in.ok()) return false;
  // A truncated chunk keeps what is there: the caller compares records->size() with records_size.
  *records = c.substr(in.pos(), std::min<uint64_t>(r->records_size, in.remaining()));
  return true;
}
bool Parse(std::string_view c, MessageIndex* r) {
  ByteReader in(c);
  r->channel_id = in.U16();
  ByteReader body(in.Raw(in.U32()));
  r->entries.clear();
  while (in.ok() && body.remaining() >= 16) {
    const uint64_t t = body.U64();
    const uint64_t o = body.U64();
    r->entries.push_back({t, o});
  }
  return in.ok() && body.remaining() == 0;
}
bool Parse(std::string_view c, ChunkIndex* r) {
  ByteReader in(c);
  r->message_start_time = in.U64();
  r->message_end_time = in.U64();
  r->chunk_start_offset = in.U64();
  r->chunk_length = in.U64();
  r->message_index_offsets = in.U16U64Map();
  r->message_index_length = in.U64();
  r->compression = in.Str();
  r->compressed_size = in.U64();
  r->uncompressed_size = in.U64();
  return in.ok();
}
bool Parse(std::string_view c, Statistics* r) {
  ByteReader in(c);
  r->message_count = in.U64();
  r->schema_count = in.U16();
  r->channel_count = in.U32();
  r->attachment_count = in.U32();
  r->metadata_count = in.U32();
  r->chunk_count = in.U32();
  r->message_start_time = in.U64();
  r->message_end_time = in.U64();
  r->channel_message_counts = in.U16U64Map();
  return in.ok();
}
bool Parse(std::string_view c, Metadata* r) {
  ByteReader in(c);
  r->name = in.Str();
  r->metadata = in.StrMap();
  return in.ok();
}
bool Parse(std::string_view c, MetadataIndex* r) {
  ByteReader in(c);
  r->offset = in.U64();
  r->length = in.U64();
  r->name = in.Str();
  return in.ok();
}
bool Parse(std::string_view c, SummaryOffset* r) {
  ByteReader in(c);
  r->group_opcode = static_cast<Op>(in.U8());
  r->group_start = in.U64();
  r->group_length = in.U64();
  return in.ok();
}
bool ParseDataEnd(std::string_view c, uint32_t* crc) {
  ByteReader in(c);
  *crc = in.U32();
  return in.ok();
}

void AppendRecord(std::string* out, Op op, std::string_view content) {
  ByteWriter w(out);
  w.U8(static_cast<uint8_t>(op));
  w.U64(content.size());
  w.Raw(content);
}

}  // namespace locomanip::record
