// The layout of a ring segment and the one read of it (ipc/DESIGN.md, "Ring"). Every reader of a ring reads
// through ReadNextRing(): the typed RingReader<T> and the recorder's and black box's taps
// (record/channel_tap.hpp), which know the message only by the segment header's size and capacity. The slot
// offsets come from the typed slot struct (RingLayout::Of<T>() static_asserts that the size-only layout
// equals it), never from literals.
//
// Segment body (after the 128-byte SegmentHeader):
//   RingControl                        head (u64) on its own cache line, then the futex wake line
//   slot[k], k < capacity              { seq (u64), payload }, packed (8-byte aligned)
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "ipc/segment.hpp"
#include "ipc/word_copy.hpp"

namespace locomanip::ipc {

namespace detail {
struct alignas(kCacheLine) RingControl {
  std::atomic<uint64_t> head;
  char pad0[kCacheLine - sizeof(std::atomic<uint64_t>)];
  std::atomic<uint32_t> wake_word;
  std::atomic<uint32_t> waiters;
};
static_assert(sizeof(RingControl) == 2 * kCacheLine);

template <class T>
struct RingSlot {
  std::atomic<uint64_t> seq;
  T payload;
};
}  // namespace detail

// Where message i lives in a ring segment's body, for `capacity` messages of `message_size` bytes (the
// segment header's, or sizeof(T)). Trivially copyable: the readers keep one by value.
struct RingLayout {
  // The payload's offset in a slot and the slots' alignment, taken from the slot struct itself (a payload of
  // 8-byte words stands for every message: the ShmMessage concept bounds their alignment by 8).
  static constexpr std::size_t kPayloadOffset = offsetof(detail::RingSlot<uint64_t>, payload);
  static constexpr std::size_t kSlotAlign = alignof(detail::RingSlot<uint64_t>);
  static constexpr std::size_t kSlotsOffset = sizeof(detail::RingControl);

  std::size_t message_size = 0;
  uint32_t capacity = 0;
  std::size_t slot_stride = 0;  // sizeof(RingSlot<T>)

  static constexpr RingLayout For(std::size_t size, uint32_t capacity) noexcept {
    return RingLayout{size, capacity, (kPayloadOffset + size + kSlotAlign - 1) / kSlotAlign * kSlotAlign};
  }
  // The layout of RingSlot<T>, checked against the struct the writer uses.
  template <class T>
  static constexpr RingLayout Of(uint32_t capacity) noexcept {
    static_assert(offsetof(detail::RingSlot<T>, payload) == kPayloadOffset);
    static_assert(sizeof(detail::RingSlot<T>) == For(sizeof(T), 1).slot_stride);
    return For(sizeof(T), capacity);
  }
  constexpr std::size_t body_size() const noexcept {
    return kSlotsOffset + std::size_t{capacity} * slot_stride;
  }
  constexpr std::size_t segment_size() const noexcept { return sizeof(SegmentHeader) + body_size(); }
  constexpr std::size_t slot_offset(uint64_t i) const noexcept {
    return kSlotsOffset + static_cast<std::size_t>(i % capacity) * slot_stride;
  }
};
static_assert(std::is_trivially_copyable_v<RingLayout>);
static_assert(RingLayout::kPayloadOffset == 8 && RingLayout::kSlotAlign == 8);

// A reader's own position in a ring: the next message index and the messages it lost to overwriting.
struct RingCursor {
  uint64_t next = 0;
  uint64_t lost = 0;
};
static_assert(std::is_trivially_copyable_v<RingCursor>);

// Messages written so far (the head). @realtime.
inline uint64_t RingHead(const std::byte* body) noexcept {
  return reinterpret_cast<const detail::RingControl*>(body)->head.load(std::memory_order_acquire);
}
// The index of the oldest message a ring of `capacity` still holds after `head` writes.
constexpr uint64_t RingOldestRetained(uint64_t head, uint32_t capacity) noexcept {
  return head > capacity ? head - capacity : 0;
}

// Copies the first `bytes` bytes (a multiple of 8, at most layout.message_size) of message cursor->next of
// the ring body `body` into `out` and advances the cursor. False when the reader is caught up. Messages
// overwritten before this reader got to them are skipped and added to cursor->lost, exactly: every index
// below the final head is delivered or counted lost once. Never spins on a slot (a writer killed mid-write
// cannot block a reader); bounded work per call. @realtime: lock-free, no allocation.
//
// The protocol: ipc/DESIGN.md. h = head (acquire) synchronises with the writer's release of it; a slot whose
// seq is not 2c + 2 holds (or is being rewritten for) a later message; the acquire fence after the copy
// orders the payload loads before the re-load of seq, so a payload word of a newer write implies a changed
// seq.
inline bool ReadNextRing(const std::byte* body, const RingLayout& layout, RingCursor* cursor, void* out,
                         std::size_t bytes) noexcept {
  const uint64_t capacity = layout.capacity;
  for (;;) {
    const uint64_t h = RingHead(body);
    if (cursor->next >= h) return false;
    if (h - cursor->next > capacity) {
      cursor->lost += h - capacity - cursor->next;
      cursor->next = h - capacity;
    }
    const std::byte* slot = body + layout.slot_offset(cursor->next);
    const auto* seq = reinterpret_cast<const std::atomic<uint64_t>*>(slot);
    const uint64_t s1 = seq->load(std::memory_order_acquire);
    if (s1 != 2 * cursor->next + 2) {  // rewritten or being rewritten for a later message: this one is gone
      ++cursor->lost;
      ++cursor->next;
      continue;
    }
    detail::LoadWords(out, slot + RingLayout::kPayloadOffset, bytes);
    std::atomic_thread_fence(std::memory_order_acquire);  // SYNC POINT: payload loads before the re-check
    const uint64_t s2 = seq->load(std::memory_order_relaxed);
    ++cursor->next;
    if (s2 == s1) return true;
    ++cursor->lost;
  }
}

}  // namespace locomanip::ipc
