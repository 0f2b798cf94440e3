// Type-erased access to any latest-value channel of a stack: the newest message's MsgHeader (and raw bytes),
// read with LatestReader's own seqlock read (ReadNewest, ipc/latest_read.hpp) but without knowing T: the slot
// layout comes from the segment's own header. Used by the supervisor's staleness checks and the health tool.
// Attaching validates kind and sizes from that header instead of a compile-time type.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ipc/latest_read.hpp"
#include "ipc/message.hpp"
#include "ipc/segment.hpp"

namespace locomanip::ipc {

class ChannelPeek {
 public:
  // Attaches to an existing latest-value segment; returns nullopt when it does not exist or is another kind.
  static std::optional<ChannelPeek> Open(const std::string& stack, const std::string& channel);

  // Copies the newest complete message's header. False when nothing was written. @realtime.
  bool ReadHeader(MsgHeader* out) const noexcept;
  // Copies the newest complete message (message_size() bytes) into `out`. @realtime given a sized buffer.
  bool ReadBytes(void* out) const noexcept;
  uint32_t message_size() const noexcept { return segment_.header()->message_size; }
  std::string type_name() const;
  int32_t writer_pid() const noexcept;
  bool WriterAlive() const noexcept;
  const std::string& channel() const noexcept { return channel_; }

 private:
  ChannelPeek(SharedSegment seg, std::string channel, LatestLayout layout)
      : segment_(std::move(seg)), channel_(std::move(channel)), layout_(layout) {}
  bool Read(void* out, std::size_t bytes) const noexcept;
  SharedSegment segment_;
  std::string channel_;
  LatestLayout layout_;
};

}  // namespace locomanip::ipc
