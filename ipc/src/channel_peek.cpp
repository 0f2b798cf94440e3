#include "ipc/channel_peek.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstring>

namespace locomanip::ipc {

std::optional<ChannelPeek> ChannelPeek::Open(const std::string& stack, const std::string& channel) {
  const std::string path = SegmentPath(stack, channel);
  int fd = ::shm_open(path.c_str(), O_RDONLY, 0);
  if (fd < 0) return std::nullopt;
  SegmentHeader h{};
  const bool got = ::pread(fd, &h, sizeof(h), 0) == static_cast<ssize_t>(sizeof(h));
  ::close(fd);
  if (!got || h.magic != kSegmentMagic || h.kind != SegmentKind::kLatest || h.abi_version != kIpcAbiVersion)
    return std::nullopt;
  const LatestLayout layout = LatestLayout::ForMessageSize(h.message_size);
  if (h.message_size == 0 || h.message_size % 8 != 0 || h.total_size != layout.segment_size() ||
      h.capacity != kLatestSlots)
    return std::nullopt;
  SegmentSpec spec{channel, SegmentKind::kLatest, h.layout_hash, h.message_size, h.capacity, h.total_size,
                   std::string(h.type_name, strnlen(h.type_name, sizeof(h.type_name)))};
  return ChannelPeek(SharedSegment::OpenOrCreate(stack, spec), channel, layout);
}

bool ChannelPeek::Read(void* out, std::size_t bytes) const noexcept {
  return ReadNewest(segment_.body(), layout_, out, bytes) != 0;
}

bool ChannelPeek::ReadHeader(MsgHeader* out) const noexcept { return Read(out, sizeof(MsgHeader)); }
bool ChannelPeek::ReadBytes(void* out) const noexcept { return Read(out, message_size()); }

std::string ChannelPeek::type_name() const {
  const auto* h = segment_.header();
  return std::string(h->type_name, strnlen(h->type_name, sizeof(h->type_name)));
}
int32_t ChannelPeek::writer_pid() const noexcept {
  return segment_.header()->writer_pid.load(std::memory_order_acquire);
}
bool ChannelPeek::WriterAlive() const noexcept {
  return ProcessRunning(writer_pid(), segment_.header()->writer_start_time.load(std::memory_order_acquire));
}

}  // namespace locomanip::ipc
