// Ring channel: one writer streams events or log records; any number of readers each consume all of them at their
// own pace, with their own cursor (single producer, many independent readers). The writer never waits: when a
// reader falls more than `capacity` messages behind, the oldest messages are overwritten and that reader is told
// exactly how many it lost.
//
// Memory layout of the segment body (the structs and the one read of it, used by every reader of a ring,
// typed or not: ipc/ring_read.hpp):
//
//   +---------------------------------+ control line
//   | head (u64): messages written    |  message i (0-based) lives in slot i % capacity
//   +---------------------------------+ wake line
//   | wake_word (u32), waiters (u32)  |
//   +---------------------------------+
//   | slot k: seq (u64) | payload T   |  seq = 2i + 1 while message i is written, 2i + 2 once complete
//   +---------------------------------+
//
// Writer, message i:  slot.seq = 2i+1; fence(release); payload; slot.seq = 2i+2 (release); head = i+1 (release).
// Reader at cursor c: h = head (acquire). c == h: empty. h - c > capacity: messages c .. h-capacity-1 are gone,
//                     lost += h - capacity - c, c = h - capacity. Then s1 = slot.seq (acquire); if s1 != 2c+2 the
//                     slot has been (or is being) rewritten for a later message, so message c is lost: lost += 1,
//                     c += 1 — never spin on a slot, so a writer killed mid-write cannot block a reader. Otherwise
//                     copy, fence(acquire), re-check seq: unchanged → delivered; changed → lost += 1.
// Every index below the final head is either delivered or counted lost exactly once: losses are exact.
#pragma once

#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <string>

#include "ipc/futex.hpp"
#include "ipc/message.hpp"
#include "ipc/ring_read.hpp"
#include "ipc/segment.hpp"
#include "ipc/word_copy.hpp"

namespace locomanip::ipc {

template <ShmMessage T>
SegmentSpec RingSpec(const std::string& channel, uint32_t capacity) {
  return SegmentSpec{channel,
                     SegmentKind::kRing,
                     LayoutHash<T>(),
                     static_cast<uint32_t>(sizeof(T)),
                     capacity,
                     RingLayout::Of<T>(capacity).segment_size(),
                     T::kTypeName};
}

template <ShmMessage T>
class RingChannelBase {
 public:
  uint32_t capacity() const noexcept { return layout_.capacity; }
  uint64_t written() const noexcept { return control()->head.load(std::memory_order_acquire); }
  const std::string& path() const noexcept { return segment_.path(); }
  bool WriterAlive() const noexcept {
    return ProcessAlive(segment_.header()->writer_pid.load(std::memory_order_acquire));
  }

 protected:
  RingChannelBase(const std::string& stack, const std::string& channel, uint32_t capacity)
      : segment_(SharedSegment::OpenOrCreate(stack, RingSpec<T>(channel, capacity))),
        layout_(RingLayout::Of<T>(capacity)) {}
  detail::RingControl* control() const noexcept { return reinterpret_cast<detail::RingControl*>(segment_.body()); }
  detail::RingSlot<T>* slot(uint64_t i) const noexcept {
    return reinterpret_cast<detail::RingSlot<T>*>(segment_.body() + layout_.slot_offset(i));
  }
  SharedSegment segment_;
  RingLayout layout_;
};

template <ShmMessage T>
class RingWriter : public RingChannelBase<T> {
 public:
  RingWriter(const std::string& stack, const std::string& channel, uint32_t capacity, uint32_t writer_id = 0)
      : RingChannelBase<T>(stack, channel, capacity),
        writer_id_(writer_id != 0 ? writer_id : static_cast<uint32_t>(::getpid())) {
    this->segment_.ClaimWriter();
    next_ = this->control()->head.load(std::memory_order_acquire);
  }

  // Fills the header and appends. @realtime: wait-free, no allocation.
  void Push(T& msg, int64_t stamp_ns) noexcept {
    const uint64_t i = next_++;
    msg.header.version = T::kVersion;
    msg.header.writer_id = writer_id_;
    msg.header.seq = i + 1;
    msg.header.stamp_ns = stamp_ns;
    detail::RingSlot<T>* s = this->slot(i);
    s->seq.store(2 * i + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);  // SYNC POINT: odd mark before payload words
    detail::StoreWords(&s->payload, &msg, sizeof(T));
    s->seq.store(2 * i + 2, std::memory_order_release);  // SYNC POINT: payload before even mark
    detail::RingControl* c = this->control();
    c->head.store(i + 1, std::memory_order_release);  // SYNC POINT: slot complete before head covers it
    c->wake_word.fetch_add(1, std::memory_order_release);
    if (c->waiters.load(std::memory_order_acquire) != 0) FutexWake(&c->wake_word, 1 << 30);
  }

 private:
  uint32_t writer_id_;
  uint64_t next_;
};

enum class RingStartAt : uint8_t { kOldestRetained, kNewest };

template <ShmMessage T>
class RingReader : public RingChannelBase<T> {
 public:
  RingReader(const std::string& stack, const std::string& channel, uint32_t capacity,
             RingStartAt start = RingStartAt::kNewest)
      : RingChannelBase<T>(stack, channel, capacity) {
    const uint64_t h = this->control()->head.load(std::memory_order_acquire);
    cursor_.next = start == RingStartAt::kNewest ? h : RingOldestRetained(h, capacity);
  }

  // Takes the next message. Returns false when the reader is caught up. Messages overwritten before this
  // reader got to them are added to lost(). @realtime: lock-free, no allocation, bounded work per call
  // (ReadNextRing, the one read of every ring reader: ipc/ring_read.hpp).
  bool TryRead(T* out) noexcept {
    return ReadNextRing(this->segment_.body(), this->layout_, &cursor_, out, sizeof(T));
  }

  // Messages this reader lost to overwriting so far.
  uint64_t lost() const noexcept { return cursor_.lost; }
  uint64_t cursor() const noexcept { return cursor_.next; }

  // Sleeps until the writer appends past this reader's cursor, or timeout. Returns true if data is available.
  bool Wait(int64_t timeout_ns) noexcept {
    detail::RingControl* c = this->control();
    const uint32_t word = c->wake_word.load(std::memory_order_acquire);
    if (c->head.load(std::memory_order_acquire) > cursor_.next) return true;
    c->waiters.fetch_add(1, std::memory_order_acq_rel);
    FutexWait(&c->wake_word, word, timeout_ns);
    c->waiters.fetch_sub(1, std::memory_order_acq_rel);
    return c->head.load(std::memory_order_acquire) > cursor_.next;
  }

 private:
  RingCursor cursor_;
};

}  // namespace locomanip::ipc
