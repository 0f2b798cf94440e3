#include "ipc/channel_peek.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstring>

#include "ipc/latest_channel.hpp"

namespace locomanip::ipc {
namespace {
// Slot stride of LatestSlot<T> for a message of `size` bytes: 16 bytes of seq + pad, then the payload, rounded up
// to the slot's 64-byte alignment. Checked against the typed layout by a static_assert in the tests.
std::size_t SlotStride(std::size_t size) { return (16 + size + kCacheLine - 1) / kCacheLine * kCacheLine; }
}  // namespace

std::optional<ChannelPeek> ChannelPeek::Open(const std::string& stack, const std::string& channel) {
  const std::string path = SegmentPath(stack, channel);
  int fd = ::shm_open(path.c_str(), O_RDONLY, 0);
  if (fd < 0) return std::nullopt;
  SegmentHeader h{};
  const bool got = ::pread(fd, &h, sizeof(h), 0) == static_cast<ssize_t>(sizeof(h));
  ::close(fd);
  if (!got || h.magic != kSegmentMagic || h.kind != SegmentKind::kLatest || h.abi_version != kIpcAbiVersion)
    return std::nullopt;
  const std::size_t expected = sizeof(SegmentHeader) + sizeof(detail::LatestControl) +
                               kLatestSlots * SlotStride(h.message_size);
  if (h.total_size != expected || h.capacity != kLatestSlots) return std::nullopt;
  SegmentSpec spec{channel, SegmentKind::kLatest, h.layout_hash, h.message_size, h.capacity, h.total_size,
                   std::string(h.type_name, strnlen(h.type_name, sizeof(h.type_name)))};
  return ChannelPeek(SharedSegment::OpenOrCreate(stack, spec), channel);
}

bool ChannelPeek::Read(void* out, std::size_t bytes) const noexcept {
  const auto* c = reinterpret_cast<const detail::LatestControl*>(segment_.body());
  const std::size_t stride = SlotStride(message_size());
  const std::byte* slots = segment_.body() + sizeof(detail::LatestControl);
  for (;;) {
    const uint64_t n = c->published.load(std::memory_order_acquire);
    if (n == 0) return false;
    const std::byte* slot = slots + (n % kLatestSlots) * stride;
    const auto* seq = reinterpret_cast<const std::atomic<uint64_t>*>(slot);
    const uint64_t s1 = seq->load(std::memory_order_acquire);
    if (s1 != 2 * n) continue;
    detail::LoadWords(out, slot + 16, bytes);
    std::atomic_thread_fence(std::memory_order_acquire);  // SYNC POINT: as in LatestReader::Read
    if (seq->load(std::memory_order_relaxed) == s1) return true;
  }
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
