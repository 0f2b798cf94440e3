#include "record/channel_tap.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <cerrno>

#include <cstring>

#include "ipc/latest_channel.hpp"
#include "ipc/messages/robot.hpp"
#include "ipc/messages/system.hpp"
#include "ipc/ring_channel.hpp"
#include "ipc/word_copy.hpp"

namespace locomanip::record {
namespace {

constexpr std::size_t LatestStride(std::size_t size) {
  return (16 + size + ipc::kCacheLine - 1) / ipc::kCacheLine * ipc::kCacheLine;
}
constexpr std::size_t RingStride(std::size_t size) {
  return 8 + size;
}

// The strides derived from the segment header must be the typed channels' slot sizes.
static_assert(sizeof(ipc::detail::LatestSlot<ipc::Go2State>) == LatestStride(sizeof(ipc::Go2State)));
static_assert(sizeof(ipc::detail::LatestSlot<ipc::MsgHeader>) == LatestStride(sizeof(ipc::MsgHeader)));
static_assert(offsetof(ipc::detail::LatestSlot<ipc::Go2State>, payload) == 16);
static_assert(sizeof(ipc::detail::RingSlot<ipc::LogEvent>) == RingStride(sizeof(ipc::LogEvent)));
static_assert(offsetof(ipc::detail::RingSlot<ipc::LogEvent>, payload) == 8);

}  // namespace

std::unique_ptr<ChannelTap> ChannelTap::Open(const std::string& stack, const std::string& channel,
                                             std::string* why) {
  const std::string path = ipc::SegmentPath(stack, channel);
  const int fd = ::shm_open(path.c_str(), O_RDONLY, 0);
  if (fd < 0) {
    *why = "cannot open " + path + ": " + std::strerror(errno);
    return nullptr;
  }
  struct stat st {};
  ipc::SegmentHeader h{};
  // A creator goes shm_open → ftruncate (zero-filled) → header fields → `initialised` (ipc/src/segment.cpp):
  // a file still empty, or with a blank or our magic but no `initialised` yet, is one being created and
  // reported as not initialised yet (the recorder tries again at its next scan), not as foreign — the
  // recorder scans at every poll while a stack starts, and caught creators in the middle.
  if (::fstat(fd, &st) == 0 && st.st_size == 0) {
    ::close(fd);
    *why = path + ": not initialised yet (being created)";
    return nullptr;
  }
  const bool got = static_cast<std::size_t>(st.st_size) >= sizeof(h) &&
                   ::pread(fd, &h, sizeof(h), 0) == static_cast<ssize_t>(sizeof(h));
  if (!got) {
    ::close(fd);
    *why = path + ": too small or unreadable";
    return nullptr;
  }
  if ((h.magic == 0 || h.magic == ipc::kSegmentMagic) && h.initialised.load(std::memory_order_acquire) != 1) {
    ::close(fd);
    *why = path + ": not initialised yet (being created)";
    return nullptr;
  }
  if (h.magic != ipc::kSegmentMagic || h.abi_version != ipc::kIpcAbiVersion) {
    ::close(fd);
    *why = path + ": not a locomanip segment of this ABI";
    return nullptr;
  }
  if (h.initialised.load(std::memory_order_acquire) != 1) {
    ::close(fd);
    *why = path + ": not initialised yet";
    return nullptr;
  }
  std::size_t stride = 0, expected = 0;
  if (h.kind == ipc::SegmentKind::kLatest) {
    stride = LatestStride(h.message_size);
    expected = sizeof(ipc::SegmentHeader) + sizeof(ipc::detail::LatestControl) + ipc::kLatestSlots * stride;
    if (h.capacity != ipc::kLatestSlots) expected = 0;
  } else if (h.kind == ipc::SegmentKind::kRing) {
    stride = RingStride(h.message_size);
    expected =
        sizeof(ipc::SegmentHeader) + sizeof(ipc::detail::RingControl) + std::size_t{h.capacity} * stride;
    if (h.capacity == 0) expected = 0;
  } else {
    ::close(fd);
    *why = path + ": a " + std::string(ipc::ToString(h.kind)) + " segment (not recorded)";
    return nullptr;
  }
  if (h.message_size == 0 || h.message_size % 8 != 0 || expected == 0 || h.total_size != expected ||
      static_cast<std::size_t>(st.st_size) < expected) {
    ::close(fd);
    *why = path + ": inconsistent segment header";
    return nullptr;
  }
  void* base = ::mmap(nullptr, expected, PROT_READ, MAP_SHARED, fd, 0);
  ::close(fd);
  if (base == MAP_FAILED) {
    *why = "cannot map " + path + ": " + std::strerror(errno);
    return nullptr;
  }
  std::unique_ptr<ChannelTap> t(new ChannelTap());
  t->base_ = base;
  t->size_ = expected;
  t->stride_ = stride;
  t->inode_ = static_cast<uint64_t>(st.st_ino);
  t->info_.channel = channel;
  t->info_.path = path;
  t->info_.kind = h.kind;
  t->info_.type_name = std::string(h.type_name, strnlen(h.type_name, sizeof(h.type_name)));
  t->info_.layout_hash = h.layout_hash;
  t->info_.message_size = h.message_size;
  t->info_.capacity = h.capacity;
  if (h.kind == ipc::SegmentKind::kRing) {
    // Start at the oldest message still retained, so nothing written since the ring was created and not yet
    // overwritten is missed (the recorder may attach after its writer started).
    const auto* c = reinterpret_cast<const ipc::detail::RingControl*>(static_cast<std::byte*>(base) +
                                                                      sizeof(ipc::SegmentHeader));
    const uint64_t head = c->head.load(std::memory_order_acquire);
    t->cursor_ = head > h.capacity ? head - h.capacity : 0;
  }
  return t;
}

ChannelTap::~ChannelTap() {
  if (base_ != nullptr) ::munmap(base_, size_);
}

int32_t ChannelTap::writer_pid() const noexcept {
  return static_cast<const ipc::SegmentHeader*>(base_)->writer_pid.load(std::memory_order_acquire);
}

bool ChannelTap::Next(void* out) noexcept {
  return info_.kind == ipc::SegmentKind::kLatest ? NextLatest(out) : NextRing(out);
}

// ipc::LatestReader::Read on an untyped slot, plus "only if newer than what we returned last".
bool ChannelTap::NextLatest(void* out) noexcept {
  const std::byte* body = static_cast<const std::byte*>(base_) + sizeof(ipc::SegmentHeader);
  const auto* c = reinterpret_cast<const ipc::detail::LatestControl*>(body);
  const std::byte* slots = body + sizeof(ipc::detail::LatestControl);
  for (;;) {
    const uint64_t n = c->published.load(std::memory_order_acquire);
    if (n == 0 || n == cursor_) return false;
    const std::byte* slot = slots + (n % ipc::kLatestSlots) * stride_;
    const auto* seq = reinterpret_cast<const std::atomic<uint64_t>*>(slot);
    const uint64_t s1 = seq->load(std::memory_order_acquire);
    if (s1 != 2 * n) continue;  // the writer reused the slot meanwhile: reload published
    ipc::detail::LoadWords(out, slot + 16, info_.message_size);
    std::atomic_thread_fence(std::memory_order_acquire);  // SYNC POINT: payload loads before the re-check
    if (seq->load(std::memory_order_relaxed) != s1) continue;
    if (cursor_ != 0 && n > cursor_ + 1) skipped_ += n - cursor_ - 1;
    cursor_ = n;
    return true;
  }
}

// ipc::RingReader::TryRead on an untyped slot.
bool ChannelTap::NextRing(void* out) noexcept {
  const std::byte* body = static_cast<const std::byte*>(base_) + sizeof(ipc::SegmentHeader);
  const auto* c = reinterpret_cast<const ipc::detail::RingControl*>(body);
  const std::byte* slots = body + sizeof(ipc::detail::RingControl);
  const uint64_t capacity = info_.capacity;
  for (;;) {
    const uint64_t h = c->head.load(std::memory_order_acquire);
    if (cursor_ >= h) return false;
    if (h - cursor_ > capacity) {
      lost_ += h - capacity - cursor_;
      cursor_ = h - capacity;
    }
    const std::byte* slot = slots + (cursor_ % capacity) * stride_;
    const auto* seq = reinterpret_cast<const std::atomic<uint64_t>*>(slot);
    const uint64_t expected = 2 * cursor_ + 2;
    const uint64_t s1 = seq->load(std::memory_order_acquire);
    if (s1 != expected) {  // rewritten or being rewritten for a later message: this one is gone
      ++lost_;
      ++cursor_;
      continue;
    }
    ipc::detail::LoadWords(out, slot + 8, info_.message_size);
    std::atomic_thread_fence(std::memory_order_acquire);  // SYNC POINT: payload loads before the re-check
    const uint64_t s2 = seq->load(std::memory_order_relaxed);
    ++cursor_;
    if (s2 == s1) return true;
    ++lost_;
  }
}

}  // namespace locomanip::record
