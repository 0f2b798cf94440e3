#include "record/channel_tap.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <cerrno>

#include <cstring>

#include "ipc/latest_read.hpp"
#include "ipc/ring_read.hpp"

namespace locomanip::record {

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
  // The slot layout from the header's sizes, as the typed channels lay it out (ipc/latest_read.hpp,
  // ipc/ring_read.hpp); the header's total size must be that layout's.
  const ipc::LatestLayout latest = ipc::LatestLayout::ForMessageSize(h.message_size);
  const ipc::RingLayout ring = ipc::RingLayout::For(h.message_size, h.capacity);
  std::size_t expected = 0;
  if (h.kind == ipc::SegmentKind::kLatest) {
    if (h.capacity == ipc::kLatestSlots) expected = latest.segment_size();
  } else if (h.kind == ipc::SegmentKind::kRing) {
    if (h.capacity != 0) expected = ring.segment_size();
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
  t->latest_ = latest;
  t->ring_ = ring;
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
    t->ring_cursor_.next = ipc::RingOldestRetained(ipc::RingHead(t->body()), h.capacity);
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

// The newest message if it is newer than the one returned last (the one seqlock read of ipc/latest_read.hpp).
bool ChannelTap::NextLatest(void* out) noexcept {
  const uint64_t n = ipc::ReadNewest(body(), latest_, out, info_.message_size, latest_seen_);
  if (n == 0) return false;
  if (latest_seen_ != 0 && n > latest_seen_ + 1) skipped_ += n - latest_seen_ - 1;
  latest_seen_ = n;
  return true;
}

// The next message of the ring (the one ring read of ipc/ring_read.hpp).
bool ChannelTap::NextRing(void* out) noexcept {
  return ipc::ReadNextRing(body(), ring_, &ring_cursor_, out, info_.message_size);
}

}  // namespace locomanip::record
