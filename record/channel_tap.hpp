// Type-erased, read-only taps on a stack's shared-memory channels, for the recorder: any latest-value or ring
// segment, whatever its message type, described by the segment's own header (ipc/segment.hpp). A tap maps the
// segment PROT_READ and never writes to it (unlike ipc::ChannelPeek it cannot create a segment that
// disappeared meanwhile), and reads with the channel's own protocols (ipc/DESIGN.md):
//   latest: every new published message (by `published` count): Next() returns the newest message once; the
//           sequence numbers it skipped (the writer published faster than we polled) are counted in
//           skipped().
//   ring:   every message from the oldest one still retained at attach time, in order; the ones overwritten
//           before we got to them are counted, exactly, in lost().
// Slot layouts are the typed channels' (static_asserts in channel_tap.cpp tie them to latest_channel.hpp and
// ring_channel.hpp).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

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
  uint64_t lost() const noexcept { return lost_; }        // ring: overwritten before read
  uint64_t skipped() const noexcept { return skipped_; }  // latest: publications between two reads
  int32_t writer_pid() const noexcept;
  uint64_t inode() const noexcept { return inode_; }  // of the segment file, to notice a re-created segment

 private:
  ChannelTap() = default;
  bool NextLatest(void* out) noexcept;
  bool NextRing(void* out) noexcept;

  TapInfo info_;
  void* base_ = nullptr;
  std::size_t size_ = 0;
  std::size_t stride_ = 0;
  uint64_t cursor_ = 0;  // latest: last `published` value read; ring: next message index
  uint64_t lost_ = 0;
  uint64_t skipped_ = 0;
  uint64_t inode_ = 0;
};

}  // namespace locomanip::record
