// Type-erased, read-only taps on a stack's shared-memory channels, for the recorder: any latest-value or ring
// segment, whatever its message type, described by the segment's own header (ipc/segment.hpp). A tap maps the
// segment PROT_READ and never writes to it (unlike ipc::ChannelPeek it cannot create a segment that
// disappeared meanwhile), and reads with the channel's own protocols (ipc/DESIGN.md):
//   latest: every new published message (by `published` count): Next() returns the newest message once; the
//           sequence numbers it skipped (the writer published faster than we polled) are counted in
//           skipped().
//   ring:   every message from the oldest one still retained at attach time, in order; the ones overwritten
//           before we got to them are counted, exactly, in lost().
// The reads are the typed readers' own (ipc::ReadNewest, ipc::ReadNextRing), with the slot layout computed
// from the segment header's sizes (ipc::LatestLayout, ipc::RingLayout: the typed slot structs' layout).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "ipc/latest_read.hpp"
#include "ipc/ring_read.hpp"
#include "ipc/segment.hpp"

namespace locomanip::record {

struct TapInfo {
  std::string channel;
  std::string path;  // "/locomanip.<stack>.<channel>"
  ipc::SegmentKind kind = ipc::SegmentKind::kLatest;
  std::string type_name;
  uint64_t layout_hash = 0;
  uint32_t message_size = 0;
  uint32_t capacity = 0;
};

class ChannelTap {
 public:
  // Maps an existing latest or ring segment. nullptr with *why set when it does not exist, is another kind
  // (mailbox, clock), is not initialised yet, or its header is inconsistent.
  static std::unique_ptr<ChannelTap> Open(const std::string& stack, const std::string& channel,
                                          std::string* why);
  ~ChannelTap();
  ChannelTap(const ChannelTap&) = delete;
  ChannelTap& operator=(const ChannelTap&) = delete;

  const TapInfo& info() const noexcept { return info_; }
  // Copies the next message (info().message_size bytes) into out. False when there is nothing new.
  bool Next(void* out) noexcept;
  uint64_t lost() const noexcept { return ring_cursor_.lost; }  // ring: overwritten before read
  uint64_t skipped() const noexcept { return skipped_; }  // latest: publications between two reads
  int32_t writer_pid() const noexcept;
  uint64_t inode() const noexcept { return inode_; }  // of the segment file, to notice a re-created segment

 private:
  ChannelTap() = default;
  bool NextLatest(void* out) noexcept;
  bool NextRing(void* out) noexcept;

  const std::byte* body() const noexcept {
    return static_cast<const std::byte*>(base_) + sizeof(ipc::SegmentHeader);
  }

  TapInfo info_;
  void* base_ = nullptr;
  std::size_t size_ = 0;
  ipc::LatestLayout latest_;
  ipc::RingLayout ring_;
  uint64_t latest_seen_ = 0;  // latest: the number (`published` count) of the message returned last
  ipc::RingCursor ring_cursor_;
  uint64_t skipped_ = 0;
  uint64_t inode_ = 0;
};

}  // namespace locomanip::record
