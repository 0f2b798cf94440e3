#include "record/mcap_reader.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "record/crc32.hpp"

namespace locomanip::record {
namespace {

constexpr uint64_t kFooterRecordSize = kRecordPrefix + 8 + 8 + 4;
constexpr uint64_t kDataEndRecordSize = kRecordPrefix + 4;
constexpr uint64_t kMaxChunkUncompressed = 1ull << 28;  // sanity bound on a chunk's claimed size (writers use ~1 MB)

std::string Hex32(uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof(b), "0x%08x", v);
  return b;
}

std::string HexBytes(std::string_view bytes) {
  std::string s;
  for (unsigned char c : bytes) {
    char b[4];
    std::snprintf(b, sizeof(b), "%02x", c);
    if (!s.empty()) s += ' ';
    s += b;
  }
  return s;
}

bool KnownOpcode(uint8_t op) {
  return (op >= 0x01 && op <= 0x0F) || op >= 0x80;
}

// Decompresses a zstd frame, or as much of it as the (possibly truncated) input yields. Returns false on a
// decompression error; *out holds what was produced before it.
bool ZstdDecompress(std::string_view in, uint64_t expected, std::string* out, std::string* error) {
  out->clear();
  ZSTD_DStream* ds = ZSTD_createDStream();
  if (ds == nullptr) {
    *error = "cannot create a zstd decompression context";
    return false;
  }
  ZSTD_initDStream(ds);
  // The output grows with what the frame really yields, up to `expected`: sizing it to the header's claim first
  // let a 2 KB damaged file cost gigabytes before decompression had produced a byte (found by fuzzing).
  constexpr uint64_t kInitialOutput = 1u << 16;
  out->resize(static_cast<std::size_t>(std::min<uint64_t>(expected, std::max<uint64_t>(kInitialOutput, 4 * in.size()))));
  ZSTD_inBuffer ib{in.data(), in.size(), 0};
  ZSTD_outBuffer ob{out->data(), out->size(), 0};
  bool ok = true;
  // Until the frame ends, an error, or the input runs out with room left in the output (zstd then has nothing
  // more to give: a truncated frame). A full output with the input consumed can still hold pending data, so the
  // loop goes on growing it rather than stopping at the end of the input.
  for (;;) {
    const std::size_t in_before = ib.pos, out_before = ob.pos;
    const std::size_t r = ZSTD_decompressStream(ds, &ob, &ib);
    if (ZSTD_isError(r)) {
      *error = std::string("zstd: ") + ZSTD_getErrorName(r);
      ok = false;
      break;
    }
    if (r == 0) break;  // frame complete
    if (ob.pos == ob.size && ob.size < expected) {
      out->resize(static_cast<std::size_t>(std::min<uint64_t>(expected, 2 * ob.size)));
      ob.dst = out->data();
      ob.size = out->size();
      continue;
    }
    if (ob.pos < ob.size) {
      // Room left: zstd stopped for want of input. At the end of the input (or without progress) a truncated
      // frame ends here.
      if (ib.pos == ib.size || (ib.pos == in_before && ob.pos == out_before)) break;
      continue;
    }
    // Output full at `expected` but the frame is not finished: more data than the chunk header claims.
    char probe[1];
    ZSTD_outBuffer pb{probe, 1, 0};
    const std::size_t r2 = ZSTD_decompressStream(ds, &pb, &ib);
    if (ZSTD_isError(r2) || pb.pos > 0) {
      *error = "decompressed data is larger than the chunk's uncompressed_size";
      ok = false;
    }
    break;
  }
  out->resize(ob.pos);
  ZSTD_freeDStream(ds);
  return ok;
}

}  // namespace

McapReader::McapReader(const std::string& path, ReaderOptions options) : path_(path), options_(options) {
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw McapError("cannot open " + path + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0) {
    ::close(fd_);
    throw McapError("cannot stat " + path + ": " + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) {
    ::close(fd_);
    throw McapError(path + " is a directory, not an MCAP file");
  }
  size_ = static_cast<uint64_t>(st.st_size);
  std::string magic;
  ReadAt(0, std::min<uint64_t>(size_, sizeof(kMcapMagic)), &magic);
  const std::string_view expected(reinterpret_cast<const char*>(kMcapMagic), sizeof(kMcapMagic));
  if (magic.size() < sizeof(kMcapMagic) && expected.substr(0, magic.size()) == magic) {
    errors_.push_back(path + ": truncated at byte " + std::to_string(size_) + ", inside the leading magic");
    return;
  }
  if (magic != expected) {
    ::close(fd_);
    fd_ = -1;
    throw McapError(path + " is not an MCAP file: it starts with bytes [" + HexBytes(magic) +
                    "], not the MCAP magic [89 4d 43 41 50 30 0d 0a] (\"\\x89MCAP0\\r\\n\")");
  }
  // Header record.
  std::string prefix;
  if (!ReadAt(8, kRecordPrefix, &prefix)) {
    Error(8, "file truncated at byte " + std::to_string(size_) + " before the end of the Header record");
    return;
  }
  ByteReader pr(prefix);
  const uint8_t op = pr.U8();
  const uint64_t len = pr.U64();
  if (op != static_cast<uint8_t>(Op::kHeader)) {
    Error(8, "the first record is opcode 0x" + HexBytes(prefix.substr(0, 1)) + ", not a Header (0x01)");
    return;
  }
  std::string content;
  if (len > size_ - 8 - kRecordPrefix || !ReadAt(8 + kRecordPrefix, len, &content)) {
    Error(8, "file truncated at byte " + std::to_string(size_) + " inside the Header record");
    return;
  }
  if (!Parse(content, &header_)) {
    Error(8, "malformed Header record");
    return;
  }
  header_ok_ = true;
  data_start_ = 8 + kRecordPrefix + len;
  if (options_.use_summary) {
    LoadSummary();
  } else {
    summary_problem_ = "not used (linear scan requested)";
  }
}

McapReader::~McapReader() {
  if (fd_ >= 0) ::close(fd_);
}

bool McapReader::ReadAt(uint64_t offset, uint64_t size, std::string* out) const {
  out->clear();
  if (offset > size_) return false;
  const uint64_t n = std::min(size, size_ - offset);
  out->resize(static_cast<std::size_t>(n));
  uint64_t done = 0;
  while (done < n) {
    const ssize_t r = ::pread(fd_, out->data() + done, n - done, static_cast<off_t>(offset + done));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    done += static_cast<uint64_t>(r);
  }
  out->resize(static_cast<std::size_t>(done));
  return done == size;
}

void McapReader::Error(uint64_t offset, const std::string& what) {
  errors_.push_back(path_ + " at byte " + std::to_string(offset) + ": " + what);
}

void McapReader::LoadSummary() {
  const std::string_view magic(reinterpret_cast<const char*>(kMcapMagic), sizeof(kMcapMagic));
  if (size_ < data_start_ + kFooterRecordSize + sizeof(kMcapMagic)) {
    summary_problem_ = "no Footer: the file is too short (truncated, or the recording was not closed)";
    return;
  }
  std::string tail;
  ReadAt(size_ - kFooterRecordSize - sizeof(kMcapMagic), kFooterRecordSize + sizeof(kMcapMagic), &tail);
  if (tail.substr(kFooterRecordSize) != magic) {
    summary_problem_ = "no trailing magic: the file is truncated or the recording was not closed";
    return;
  }
  ByteReader fr(tail);
  if (fr.U8() != static_cast<uint8_t>(Op::kFooter) || fr.U64() != 20) {
    summary_problem_ = "the record before the trailing magic is not a Footer";
    return;
  }
  Footer footer;
  Parse(std::string_view(tail).substr(kRecordPrefix, 20), &footer);
  const uint64_t footer_offset = size_ - kFooterRecordSize - sizeof(kMcapMagic);
  if (footer.summary_start == 0) {
    summary_problem_ = "the file has no summary section";
    return;
  }
  if (footer.summary_start < data_start_ + kDataEndRecordSize || footer.summary_start > footer_offset ||
      footer.summary_offset_start < footer.summary_start || footer.summary_offset_start > footer_offset) {
    summary_problem_ = "the Footer's summary offsets are out of range (corrupted Footer)";
    return;
  }
  std::string summary;
  ReadAt(footer.summary_start, footer_offset - footer.summary_start, &summary);
  if (options_.verify_crcs && footer.summary_crc != 0) {
    Crc32 crc;
    crc.Update(summary.data(), summary.size());
    crc.Update(tail.data(), kRecordPrefix + 16);
    if (crc.value() != footer.summary_crc) {
      ++crc_errors_;
      summary_problem_ = "summary CRC mismatch (stored " + Hex32(footer.summary_crc) + ", computed " +
                         Hex32(crc.value()) + ")";
      Error(footer.summary_start, summary_problem_ + "; reading by linear scan");
      return;
    }
  }
  if (!ParseSummary(summary, footer.summary_start, footer.summary_offset_start)) {
    schemas_.clear();
    channels_.clear();
    statistics_.reset();
    chunk_indexes_.clear();
    metadata_indexes_.clear();
    summary_offsets_.clear();
    Error(footer.summary_start, summary_problem_ + "; reading by linear scan");
    return;
  }
  // DataEnd is the record just before the summary.
  std::string de;
  ReadAt(footer.summary_start - kDataEndRecordSize, kDataEndRecordSize, &de);
  ByteReader dr(de);
  if (dr.U8() != static_cast<uint8_t>(Op::kDataEnd) || dr.U64() != 4) {
    summary_problem_ = "no DataEnd record before the summary section";
    Error(footer.summary_start, summary_problem_ + "; reading by linear scan");
    return;
  }
  summary_start_ = footer.summary_start;
  data_end_offset_ = footer.summary_start - kDataEndRecordSize;
  for (const auto& ci : chunk_indexes_) {
    if (ci.chunk_start_offset < data_start_ || ci.chunk_start_offset + ci.chunk_length > data_end_offset_) {
      summary_problem_ = "a chunk index points outside the data section";
      Error(footer.summary_start, summary_problem_ + "; reading by linear scan");
      return;
    }
  }
  std::sort(chunk_indexes_.begin(), chunk_indexes_.end(), [](const ChunkIndex& a, const ChunkIndex& b) {
    return a.chunk_start_offset < b.chunk_start_offset;
  });
  summary_used_ = true;
}

bool McapReader::ParseSummary(const std::string& bytes, uint64_t base, uint64_t summary_offset_start) {
  uint64_t pos = 0;
  const uint64_t records_end = summary_offset_start - base;
  while (pos < bytes.size()) {
    if (bytes.size() - pos < kRecordPrefix) {
      summary_problem_ = "truncated record in the summary section";
      return false;
    }
    ByteReader pr(std::string_view(bytes).substr(pos, kRecordPrefix));
    const auto op = static_cast<Op>(pr.U8());
    const uint64_t len = pr.U64();
    if (len > bytes.size() - pos - kRecordPrefix) {
      summary_problem_ = "summary record at byte " + std::to_string(base + pos) + " overruns the summary";
      return false;
    }
    const std::string_view content = std::string_view(bytes).substr(pos + kRecordPrefix, len);
    const bool in_offsets = pos >= records_end;
    bool ok = true;
    if (in_offsets) {
      SummaryOffset so;
      ok = op == Op::kSummaryOffset && Parse(content, &so);
      if (ok) summary_offsets_.push_back(so);
    } else {
      switch (op) {
        case Op::kSchema: {
          Schema s;
          ok = Parse(content, &s) && s.id != 0;
          if (ok) schemas_[s.id] = std::move(s);
          break;
        }
        case Op::kChannel: {
          Channel c;
          ok = Parse(content, &c);
          if (ok) channels_[c.id] = std::move(c);
          break;
        }
        case Op::kChunkIndex: {
          ChunkIndex ci;
          ok = Parse(content, &ci);
          if (ok) chunk_indexes_.push_back(std::move(ci));
          break;
        }
        case Op::kStatistics: {
          Statistics st;
          ok = Parse(content, &st);
          if (ok) statistics_ = st;
          break;
        }
        case Op::kMetadataIndex: {
          MetadataIndex mi;
          ok = Parse(content, &mi);
          if (ok) metadata_indexes_.push_back(std::move(mi));
          break;
        }
        case Op::kAttachmentIndex:
          break;
        default:
          ok = KnownOpcode(static_cast<uint8_t>(op)) && static_cast<uint8_t>(op) >= 0x80;
      }
    }
    if (!ok) {
      summary_problem_ = std::string("malformed or unexpected ") + ToString(op) +
                         " record in the summary at byte " + std::to_string(base + pos);
      return false;
    }
    pos += kRecordPrefix + len;
  }
  return true;
}

bool McapReader::AddSchema(uint64_t offset, const Schema& s) {
  if (s.id == 0) return true;  // invalid id: ignored, as the spec says
  auto it = schemas_.find(s.id);
  if (it != schemas_.end() &&
      (it->second.name != s.name || it->second.encoding != s.encoding || it->second.data != s.data)) {
    Error(offset, "Schema " + std::to_string(s.id) + " differs from an earlier Schema with the same id");
    return false;
  }
  schemas_[s.id] = s;
  return true;
}

bool McapReader::AddChannel(uint64_t offset, const Channel& c) {
  auto it = channels_.find(c.id);
  if (it != channels_.end() &&
      (it->second.topic != c.topic || it->second.schema_id != c.schema_id ||
       it->second.message_encoding != c.message_encoding || it->second.metadata != c.metadata)) {
    Error(offset, "Channel " + std::to_string(c.id) + " (" + c.topic +
                      ") differs from an earlier Channel with the same id");
    return false;
  }
  channels_[c.id] = c;
  return true;
}

void McapReader::VerifyDataSection(uint64_t data_end_offset, std::string_view content) {
  reached_data_end_ = true;
  uint32_t stored = 0;
  if (!ParseDataEnd(content, &stored)) {
    Error(data_end_offset, "malformed DataEnd record");
    return;
  }
  if (!options_.verify_crcs || stored == 0) return;
  Crc32 crc;
  std::string block;
  for (uint64_t off = 0; off < data_end_offset; off += block.size()) {
    ReadAt(off, std::min<uint64_t>(1u << 20, data_end_offset - off), &block);
    if (block.empty()) break;
    crc.Update(block.data(), block.size());
  }
  if (crc.value() != stored) {
    ++crc_errors_;
    Error(data_end_offset, "data section CRC mismatch (stored " + Hex32(stored) + ", computed " +
                               Hex32(crc.value()) + "): bytes before the DataEnd record are damaged");
  }
}

// ReadAll's walk over the records of the data section.
struct McapReader::Walk {
  uint64_t end = 0;         // the end of the data section (with the summary: after the DataEnd record)
  uint64_t pos = 0;         // the next record
  std::size_t next_ci = 0;  // next chunk index (by offset) not yet reached
  uint64_t chunk_number = 0;
  uint64_t delivered = 0;  // messages given to on_message
  std::string prefix, content;
  // The record ReadRecord read last: its opcode, offset, whether the file ends inside it (a chunk only).
  Op op{};
  uint64_t record_offset = 0;
  bool truncated = false;
};

// After damage at `at`: with the summary, resume at the next indexed chunk (or the DataEnd); without, stop.
bool McapReader::Resync(Walk& w, uint64_t at, const std::string& what) {
  if (!summary_used_) {
    Error(at, what + "; no usable summary to resume from, so reading stops here");
    return false;
  }
  while (w.next_ci < chunk_indexes_.size() && chunk_indexes_[w.next_ci].chunk_start_offset <= at) ++w.next_ci;
  if (w.next_ci < chunk_indexes_.size()) {
    w.pos = chunk_indexes_[w.next_ci].chunk_start_offset;
    Error(at, what + "; resuming at the next indexed chunk (byte " + std::to_string(w.pos) + ")");
  } else {
    w.pos = data_end_offset_;
    Error(at,
          what + "; no indexed chunk follows, skipping to the DataEnd (byte " + std::to_string(w.pos) + ")");
  }
  return true;
}

// With the summary: a damaged length can make the walk step over an indexed chunk: go back to it.
void McapReader::ReturnToSkippedChunk(Walk& w) {
  while (w.next_ci < chunk_indexes_.size() && chunk_indexes_[w.next_ci].chunk_start_offset < w.pos) {
    const uint64_t skipped = chunk_indexes_[w.next_ci].chunk_start_offset;
    bool visited = false;
    for (const auto& c : chunks_) visited |= c.offset == skipped;
    if (visited) {
      ++w.next_ci;
      continue;
    }
    Error(w.pos, "the record walk stepped over the indexed chunk at byte " + std::to_string(skipped) +
                     " (a damaged record length); going back to it");
    w.pos = skipped;
    // Once only: when the index points at a record that is not a Chunk, the walk passes `skipped` again
    // without visiting it, and going back a second time loops forever (found by fuzzing).
    ++w.next_ci;
  }
}

// The record at w.pos into w.content (w.op, w.record_offset, w.truncated), w.pos past it: kRecord. A damaged
// or truncated record: reported, then kNext after a resync (w.pos moved) or kStop.
McapReader::WalkStep McapReader::ReadRecord(Walk& w) {
  if (w.pos >= w.end) {
    if (!reached_data_end_)
      Error(w.pos, summary_used_
                       ? "the data section ends without a DataEnd record"
                       : "file ends (at byte " + std::to_string(size_) +
                             ") without a DataEnd record: truncated, or the recording was not closed");
    return WalkStep::kStop;
  }
  if (!ReadAt(w.pos, kRecordPrefix, &w.prefix)) {
    Error(w.pos, "file truncated at byte " + std::to_string(size_) + " inside a record header");
    return WalkStep::kStop;
  }
  ByteReader pr(w.prefix);
  const uint8_t opcode = pr.U8();
  uint64_t len = pr.U64();
  const auto op = static_cast<Op>(opcode);
  if (summary_used_ && op == Op::kChunk) {
    // The chunk index knows this chunk's true length: a damaged length field is corrected from it.
    const auto it =
        std::lower_bound(chunk_indexes_.begin(), chunk_indexes_.end(), w.pos,
                         [](const ChunkIndex& ci, uint64_t off) { return ci.chunk_start_offset < off; });
    if (it != chunk_indexes_.end() && it->chunk_start_offset == w.pos &&
        it->chunk_length != kRecordPrefix + len) {
      Error(w.pos, "chunk " + std::to_string(w.chunk_number) + " has record length " + std::to_string(len) +
                       " but its index says " + std::to_string(it->chunk_length - kRecordPrefix) +
                       " (damaged length field); using the index");
      len = it->chunk_length - kRecordPrefix;
    }
  }
  if (!KnownOpcode(opcode) || op == Op::kHeader || op == Op::kFooter) {
    char b[64];
    std::snprintf(b, sizeof(b), "invalid record opcode 0x%02x in the data section", opcode);
    return Resync(w, w.pos, b) ? WalkStep::kNext : WalkStep::kStop;
  }
  const uint64_t avail = size_ - w.pos - kRecordPrefix;
  const bool truncated = len > avail;
  if (truncated && op != Op::kChunk) {
    if (summary_used_ && len > w.end - w.pos) {
      return Resync(w, w.pos,
                    std::string(ToString(op)) + " record length " + std::to_string(len) +
                        " runs past the data section")
                 ? WalkStep::kNext
                 : WalkStep::kStop;
    }
    Error(w.pos, std::string("file truncated at byte ") + std::to_string(size_) + " inside a " +
                     ToString(op) + " record of " + std::to_string(kRecordPrefix + len) + " bytes");
    return WalkStep::kStop;
  }
  if (summary_used_ && w.pos + kRecordPrefix + len > w.end) {
    return Resync(w, w.pos,
                  std::string(ToString(op)) + " record length " + std::to_string(len) +
                      " runs past the data section")
               ? WalkStep::kNext
               : WalkStep::kStop;
  }
  ReadAt(w.pos + kRecordPrefix, std::min(len, avail), &w.content);
  w.op = op;
  w.record_offset = w.pos;
  w.truncated = truncated;
  w.pos += kRecordPrefix + len;
  return WalkStep::kRecord;
}

// What the record ReadRecord read does: schemas and channels are added, messages (also those of chunks)
// delivered, message indexes checked, the DataEnd ends the walk (kStop, as does a truncated chunk). A
// malformed record: reported, then kNext after a resync or kStop.
McapReader::WalkStep McapReader::HandleRecord(Walk& w,
                                              const std::function<void(const MessageView&)>& on_message) {
  const uint64_t record_offset = w.record_offset;
  const std::string& content = w.content;
  bool parsed = true;
  switch (w.op) {
    case Op::kSchema: {
      Schema s;
      parsed = Parse(content, &s);
      if (parsed) AddSchema(record_offset, s);
      break;
    }
    case Op::kChannel: {
      Channel c;
      parsed = Parse(content, &c);
      if (parsed) AddChannel(record_offset, c);
      break;
    }
    case Op::kMessage: {
      MessageView m;
      parsed = Parse(content, &m);
      if (parsed) {
        if (channels_.count(m.channel_id) == 0) {
          Error(record_offset,
                "Message on channel " + std::to_string(m.channel_id) + " before its Channel record");
        } else {
          on_message(m);
          ++w.delivered;
        }
      }
      break;
    }
    case Op::kChunk: {
      if (summary_used_) {
        while (w.next_ci < chunk_indexes_.size() &&
               chunk_indexes_[w.next_ci].chunk_start_offset <= record_offset)
          ++w.next_ci;
      }
      ReadChunk(w.chunk_number, record_offset, content, w.truncated, [&](const MessageView& m) {
        on_message(m);
        ++w.delivered;
      });
      ++w.chunk_number;
      if (w.truncated) {
        w.pos = size_;
        Error(size_, "file ends inside chunk " + std::to_string(w.chunk_number - 1) +
                         ": truncated, or the recording was not closed");
        return WalkStep::kStop;
      }
      break;
    }
    case Op::kMessageIndex:
      CheckMessageIndex(record_offset, content);
      break;
    case Op::kMetadata: {
      Metadata md;
      parsed = Parse(content, &md);
      if (parsed) metadata_.push_back(std::move(md));
      break;
    }
    case Op::kDataEnd:
      VerifyDataSection(record_offset, content);
      if (!summary_used_ && summary_problem_.empty()) summary_problem_ = "no summary";
      if (!summary_used_ && options_.use_summary)
        Error(w.pos, "the data section is complete but the summary is unusable: " + summary_problem_);
      return WalkStep::kStop;
    default:
      break;  // attachments, extension records, summary-only records out of place: skipped by length
  }
  if (!parsed) {
    w.pos = record_offset;
    if (!Resync(w, record_offset, std::string("malformed ") + ToString(w.op) + " record"))
      return WalkStep::kStop;
  }
  return WalkStep::kNext;
}

uint64_t McapReader::ReadAll(const std::function<void(const MessageView&)>& on_message) {
  if (read_done_ || !header_ok_) return 0;
  read_done_ = true;
  Walk w;
  w.end = summary_used_ ? data_end_offset_ + kDataEndRecordSize : size_;
  w.pos = data_start_;
  for (;;) {
    if (summary_used_) ReturnToSkippedChunk(w);
    const WalkStep step = ReadRecord(w);
    if (step == WalkStep::kStop) break;
    if (step == WalkStep::kNext) continue;  // resynchronised
    if (HandleRecord(w, on_message) == WalkStep::kStop) break;
  }
  return w.delivered;
}

void McapReader::ReadChunk(uint64_t number, uint64_t offset, std::string_view content, bool truncated,
                           const std::function<void(const MessageView&)>& on_message) {
  ChunkInfo info;
  info.number = number;
  info.offset = offset;
  info.length = kRecordPrefix + content.size();
  last_chunk_valid_ = false;
  last_chunk_messages_.clear();
  last_chunk_number_ = number;
  const std::string name = "chunk " + std::to_string(number) + " at byte " + std::to_string(offset);
  ChunkHeaderFields h;
  std::string_view records;
  if (!Parse(content, &h, &records)) {
    info.ok = false;
    chunks_.push_back(info);
    Error(offset, name + (truncated ? ": truncated inside its header" : ": malformed chunk header"));
    return;
  }
  info.compression = h.compression;
  const bool records_truncated = records.size() < h.records_size;
  if (h.uncompressed_size > kMaxChunkUncompressed) {
    info.ok = false;
    chunks_.push_back(info);
    Error(offset,
          name + ": implausible uncompressed size " + std::to_string(h.uncompressed_size) + " (corrupted)");
    return;
  }
  std::string& plain = last_chunk_records_;
  bool complete = !records_truncated;
  if (h.compression.empty()) {
    plain.assign(records.data(), records.size());
    if (!records_truncated && plain.size() != h.uncompressed_size) {
      info.ok = false;
      chunks_.push_back(info);
      Error(offset, name + ": records are " + std::to_string(plain.size()) +
                        " bytes, uncompressed_size says " + std::to_string(h.uncompressed_size));
      return;
    }
  } else if (h.compression == "zstd") {
    std::string error;
    if (!ZstdDecompress(records, h.uncompressed_size, &plain, &error)) {
      if (!records_truncated) {
        info.ok = false;
        chunks_.push_back(info);
        Error(offset, name + ": decompression failed (" + error + "); its messages are skipped");
        return;
      }
    }
    if (complete && plain.size() != h.uncompressed_size) {
      info.ok = false;
      chunks_.push_back(info);
      Error(offset, name + ": decompression failed (decompressed to " + std::to_string(plain.size()) +
                        " bytes, uncompressed_size says " + std::to_string(h.uncompressed_size) +
                        "); its messages are skipped");
      return;
    }
  } else {
    info.ok = false;
    chunks_.push_back(info);
    Error(offset, name + ": unsupported compression '" + h.compression + "'; its messages are skipped");
    return;
  }
  if (complete && options_.verify_crcs && h.uncompressed_crc != 0) {
    info.crc_checked = true;
    const uint32_t crc = Crc32Of(plain.data(), plain.size());
    if (crc != h.uncompressed_crc) {
      ++crc_errors_;
      info.ok = false;
      chunks_.push_back(info);
      Error(offset, name + ": CRC mismatch of the uncompressed records (stored " + Hex32(h.uncompressed_crc) +
                        ", computed " + Hex32(crc) + "); its messages are skipped");
      return;
    }
  }
  // Walk the records; in a truncated chunk only those complete in the present prefix.
  uint64_t p = 0;
  bool damaged = false;
  while (p < plain.size()) {
    if (plain.size() - p < kRecordPrefix) {
      damaged = complete;
      break;
    }
    ByteReader pr(std::string_view(plain).substr(p, kRecordPrefix));
    const auto op = static_cast<Op>(pr.U8());
    const uint64_t len = pr.U64();
    if (len > plain.size() - p - kRecordPrefix) {
      damaged = complete;
      break;
    }
    const std::string_view rc = std::string_view(plain).substr(p + kRecordPrefix, len);
    bool ok = true;
    if (op == Op::kMessage) {
      MessageView m;
      ok = Parse(rc, &m);
      if (ok && channels_.count(m.channel_id) == 0) {
        Error(offset,
              name + ": message on channel " + std::to_string(m.channel_id) + " before its Channel record");
      } else if (ok) {
        last_chunk_messages_[p] = {m.channel_id, m.log_time};
        on_message(m);
        ++info.messages;
      }
    } else if (op == Op::kSchema) {
      Schema s;
      ok = Parse(rc, &s) && AddSchema(offset, s);
    } else if (op == Op::kChannel) {
      Channel c;
      ok = Parse(rc, &c) && AddChannel(offset, c);
    } else if (static_cast<uint8_t>(op) < 0x80) {
      ok = false;
    }
    if (!ok) {
      damaged = true;
      break;
    }
    p += kRecordPrefix + len;
  }
  if (damaged) {
    info.ok = false;
    Error(offset, name + ": damaged record at byte " + std::to_string(p) + " of its uncompressed records");
  }
  if (!complete) {
    info.ok = false;
    Error(offset, name + " is truncated: " + std::to_string(records.size()) + " of " +
                      std::to_string(h.records_size) + " record bytes present; " +
                      std::to_string(info.messages) +
                      " complete messages recovered from it without a CRC check");
  }
  last_chunk_valid_ = info.ok;
  chunks_.push_back(info);
}

void McapReader::CheckMessageIndex(uint64_t offset, std::string_view content) {
  MessageIndex mi;
  if (!Parse(content, &mi)) {
    Error(offset, "malformed MessageIndex record");
    return;
  }
  message_index_entries_ += mi.entries.size();
  if (!last_chunk_valid_) return;
  for (const auto& e : mi.entries) {
    auto it = last_chunk_messages_.find(e.offset);
    if (it == last_chunk_messages_.end() || it->second.first != mi.channel_id ||
        it->second.second != e.log_time) {
      Error(offset, "MessageIndex of channel " + std::to_string(mi.channel_id) + " after chunk " +
                        std::to_string(last_chunk_number_) + " points at offset " + std::to_string(e.offset) +
                        ", which is not a message of that channel with log_time " +
                        std::to_string(e.log_time));
      return;
    }
  }
}

}  // namespace locomanip::record
