// The layout of a latest-value segment and the one seqlock read of it (ipc/DESIGN.md, "Latest-value
// channel"). Every reader of a latest-value channel reads through ReadNewest(): the typed LatestReader<T>,
// the type-erased ChannelPeek (supervisor, health tool) and the recorder's and black box's taps
// (record/channel_tap.hpp), which know the message only by the segment header's size. The slot offsets come
// from the typed slot struct (LatestLayout::Of<T>() static_asserts that the size-only layout equals it),
// never from literals.
//
// Segment body (after the 128-byte SegmentHeader):
//   LatestControl                      published (u64) and published_at_ns (i64) on their own cache line,
//                                      then the futex wake line
//   slot[k], k < kLatestSlots          { seq (u64), pad (u64), payload }, each padded to the slot's alignment
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "ipc/segment.hpp"
#include "ipc/word_copy.hpp"

namespace locomanip::ipc {

namespace detail {
struct alignas(kCacheLine) LatestControl {
  std::atomic<uint64_t> published;
  // CLOCK_MONOTONIC when the newest message was announced, stored before `published`: for a consumer's
  // wake-up latency after its input (daemon/runtime/arrival_loop.hpp); not a message time.
  std::atomic<int64_t> published_at_ns;
  char pad0[kCacheLine - sizeof(std::atomic<uint64_t>) - sizeof(std::atomic<int64_t>)];
  std::atomic<uint32_t> wake_word;
  std::atomic<uint32_t> waiters;
};
static_assert(sizeof(LatestControl) == 2 * kCacheLine);

template <class T>
struct alignas(kCacheLine) LatestSlot {
  std::atomic<uint64_t> seq;
  uint64_t pad;
  T payload;
};
}  // namespace detail

inline constexpr uint32_t kLatestSlots = 4;

// Where message n lives in a latest-value segment's body, for messages of `message_size` bytes (the segment
// header's, or sizeof(T)). Trivially copyable: the readers keep one by value.
struct LatestLayout {
  // The payload's offset in a slot and the slots' alignment, taken from the slot struct itself (a payload of
  // 8-byte words stands for every message: the ShmMessage concept bounds their alignment by 8).
  static constexpr std::size_t kPayloadOffset = offsetof(detail::LatestSlot<uint64_t>, payload);
  static constexpr std::size_t kSlotAlign = alignof(detail::LatestSlot<uint64_t>);
  static constexpr std::size_t kSlotsOffset = sizeof(detail::LatestControl);

  std::size_t message_size = 0;
  std::size_t slot_stride = 0;  // sizeof(LatestSlot<T>): the payload after seq and pad, rounded to kSlotAlign

  static constexpr LatestLayout ForMessageSize(std::size_t size) noexcept {
    return LatestLayout{size, (kPayloadOffset + size + kSlotAlign - 1) / kSlotAlign * kSlotAlign};
  }
  // The layout of LatestSlot<T>, checked against the struct the writer uses.
  template <class T>
  static constexpr LatestLayout Of() noexcept {
    static_assert(offsetof(detail::LatestSlot<T>, payload) == kPayloadOffset);
    static_assert(sizeof(detail::LatestSlot<T>) == ForMessageSize(sizeof(T)).slot_stride);
    return ForMessageSize(sizeof(T));
  }
  constexpr std::size_t body_size() const noexcept { return kSlotsOffset + kLatestSlots * slot_stride; }
  constexpr std::size_t segment_size() const noexcept { return sizeof(SegmentHeader) + body_size(); }
  constexpr std::size_t slot_offset(uint64_t n) const noexcept {
    return kSlotsOffset + static_cast<std::size_t>(n % kLatestSlots) * slot_stride;
  }
};
static_assert(std::is_trivially_copyable_v<LatestLayout>);
static_assert(LatestLayout::kPayloadOffset == 16 && LatestLayout::kSlotAlign == kCacheLine);

// Copies the first `bytes` bytes (a multiple of 8, at most layout.message_size) of the newest complete
// message of the latest-value segment body `body` into `out`. Returns the message's number n >= 1 (the
// `published` count it was read at), or 0 when it copied nothing: nothing was ever published, or the newest
// message is number `seen` (0: read whatever is newest). Lock-free, no allocation, no system call: it retries
// only while the writer laps the reader, which takes kLatestSlots publications during one copy. @realtime.
//
// The protocol and why it is correct: ipc/DESIGN.md. n = published (acquire) synchronises with the writer's
// release of it, so slot n is complete (seq == 2n) unless the writer has since begun message n + kLatestSlots
// there; the acquire fence after the copy orders the payload loads before the re-load of seq, so a payload
// word of a newer write implies a changed seq.
inline uint64_t ReadNewest(const std::byte* body, const LatestLayout& layout, void* out, std::size_t bytes,
                           uint64_t seen = 0) noexcept {
  const auto* control = reinterpret_cast<const detail::LatestControl*>(body);
  for (;;) {
    const uint64_t n = control->published.load(std::memory_order_acquire);
    if (n == 0 || n == seen) return 0;
    const std::byte* slot = body + layout.slot_offset(n);
    const auto* seq = reinterpret_cast<const std::atomic<uint64_t>*>(slot);
    const uint64_t s1 = seq->load(std::memory_order_acquire);
    if (s1 != 2 * n) continue;  // slot already reused for n + kLatestSlots (or being so): reload published
    detail::LoadWords(out, slot + LatestLayout::kPayloadOffset, bytes);
    std::atomic_thread_fence(std::memory_order_acquire);  // SYNC POINT: payload loads before the re-check
    if (seq->load(std::memory_order_relaxed) == s1) return n;
  }
}

}  // namespace locomanip::ipc
