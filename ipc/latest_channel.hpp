// Latest-value channel: one writer publishes state or commands; any number of readers get the newest complete
// message. Lock-free (a multi-slot seqlock), wait-free for the writer, and robust to a writer killed at any
// instruction: the message being written is in a slot that is not yet published, so readers keep the last
// complete one and see it age.
//
// Memory layout of the segment body (after the 128-byte SegmentHeader; the structs and the one read of it,
// used by every reader of a latest-value channel, typed or not: ipc/latest_read.hpp):
//
//   +-------------------------------+  control line
//   | published (u64): count n of   |  n = 0: nothing written yet; message n lives in slot n % kSlots
//   |   completed writes            |
//   | published_at_ns (i64)         |  CLOCK_MONOTONIC of the last announcement (wake-up latency only)
//   +-------------------------------+  wake line
//   | wake_word (u32), waiters (u32)|  futex for WaitForUpdate()
//   +-------------------------------+
//   | slot 0: seq (u64) | payload T |  seq = 2n - 1 while message n is being written, 2n once complete
//   | slot 1 ...                    |
//   | slot kSlots-1                 |
//   +-------------------------------+
//
// Writer, message n:  slot.seq = 2n-1 (relaxed); fence(release); payload words; slot.seq = 2n (release);
//                     published_at_ns = now (relaxed); published = n (release); wake_word += 1; futex wake if
//                     waiters.
// Reader:             n = published (acquire); s1 = slot.seq (acquire); require s1 == 2n; copy words;
//                     fence(acquire); s2 = slot.seq (relaxed); accept iff s2 == s1. Otherwise the writer
//                     lapped the reader (it reused the slot kSlots messages later): retry with the new
//                     `published`.
//
// Overflow semantics: none — older values are overwritten by design; MsgHeader::seq tells a reader how many
// it skipped. Freshness is the reader's business: Check() classifies fresh / stale / writer gone against a
// caller- supplied time, so each consumer enforces its own timeout (the supervisor is the second layer). A
// stamp more than the process's clock-skew bound ahead of the reader's time is not fresh either (kAhead): a
// clock step, or a writer on another clock, must not make a message fresh for ever.
#pragma once

#include <time.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <string>

#include "ipc/futex.hpp"
#include "ipc/latest_read.hpp"
#include "ipc/message.hpp"
#include "ipc/segment.hpp"
#include "ipc/word_copy.hpp"

namespace locomanip::ipc {

enum class Freshness : uint8_t {
  kFresh = 0,       // newest message is younger than max_age
  kStale = 1,       // newest message is older than max_age, writer process still alive
  kWriterGone = 2,  // no live writer holds the channel (crashed, stopped, or never started) and data is stale
  kNoData = 3,      // nothing was ever written
  kAhead = 4,       // newest message is stamped ahead of the reader's time by more than MaxClockSkewNs()
};
const char* ToString(Freshness f) noexcept;

// How far ahead of a reader's time a stamp may be and still count as fresh, for every Check() of this
// process. Writer and reader on one machine and one clock differ only by the reader's own delay between
// taking its time and reading the channel (a preemption of a few ms on a loaded machine; exactly 0 on the
// lockstep clock), so the bound only has to be above that: it catches clock steps and mixed clocks, which are
// seconds to years off. Set once at start-up from --max-clock-skew-ms (runtime::ProcessContext; deployment
// key `max_clock_skew_ms`).
inline constexpr int64_t kDefaultMaxClockSkewNs = 50'000'000;
namespace detail {
inline std::atomic<int64_t> g_max_clock_skew_ns{kDefaultMaxClockSkewNs};
}  // namespace detail
inline void SetMaxClockSkewNs(int64_t ns) noexcept {
  detail::g_max_clock_skew_ns.store(ns < 0 ? 0 : ns);
}
inline int64_t MaxClockSkewNs() noexcept {
  return detail::g_max_clock_skew_ns.load(std::memory_order_relaxed);
}

template <ShmMessage T>
SegmentSpec LatestSpec(const std::string& channel) {
  return SegmentSpec{channel,
                     SegmentKind::kLatest,
                     LayoutHash<T>(),
                     static_cast<uint32_t>(sizeof(T)),
                     kLatestSlots,
                     LatestLayout::Of<T>().segment_size(),
                     T::kTypeName};
}

// Shared pieces of writer and reader: the mapping and typed views into it.
template <ShmMessage T>
class LatestChannelBase {
 public:
  const std::string& path() const noexcept { return segment_.path(); }
  SegmentHeader* header() const noexcept { return segment_.header(); }
  // Number of messages ever published on this channel. @concurrent.
  uint64_t published() const noexcept { return control()->published.load(std::memory_order_acquire); }
  // CLOCK_MONOTONIC (ns) when the newest message was announced; 0 before the first. @concurrent.
  int64_t published_at_ns() const noexcept {
    return control()->published_at_ns.load(std::memory_order_relaxed);
  }
  bool WriterAlive() const noexcept {
    return ProcessAlive(segment_.header()->writer_pid.load(std::memory_order_acquire));
  }

 protected:
  LatestChannelBase(const std::string& stack, const std::string& channel)
      : segment_(SharedSegment::OpenOrCreate(stack, LatestSpec<T>(channel))) {}
  detail::LatestControl* control() const noexcept {
    return reinterpret_cast<detail::LatestControl*>(segment_.body());
  }
  detail::LatestSlot<T>* slot(uint64_t n) const noexcept {
    return reinterpret_cast<detail::LatestSlot<T>*>(segment_.body() + kLayout.slot_offset(n));
  }
  static constexpr LatestLayout kLayout = LatestLayout::Of<T>();
  SharedSegment segment_;
};

// The single writer of a latest-value channel. Construction claims the channel (throws ipc::Error if another live
// process writes it); destruction releases it. Publish() is the real-time path.
template <ShmMessage T>
class LatestWriter : public LatestChannelBase<T> {
 public:
  LatestWriter(const std::string& stack, const std::string& channel, uint32_t writer_id = 0)
      : LatestChannelBase<T>(stack, channel),
        writer_id_(writer_id != 0 ? writer_id : static_cast<uint32_t>(::getpid())) {
    this->segment_.ClaimWriter();
    next_ = this->control()->published.load(std::memory_order_acquire) + 1;  // resume after a restart
  }

  // Fills msg.header (version, writer id, seq, stamp) and publishes a copy. @realtime: wait-free, no allocation,
  // no system call unless a reader sleeps in WaitForUpdate().
  void Publish(T& msg, int64_t stamp_ns) noexcept {
    const uint64_t n = next_++;
    msg.header.version = T::kVersion;
    msg.header.writer_id = writer_id_;
    msg.header.seq = n;
    msg.header.stamp_ns = stamp_ns;
    Store(n, msg);
  }

  // Publishes msg with its header exactly as given (version, writer id, seq, stamp): the raw path of a replay,
  // which re-publishes recorded messages as their writer stamped them. The slot protocol is Publish()'s (the
  // channel's own message count advances by one; readers that compare header.seq see the recorded numbers).
  // @realtime.
  void PublishRaw(const T& msg) noexcept { Store(next_++, msg); }

 private:
  void Store(uint64_t n, const T& msg) noexcept {
    detail::LatestSlot<T>* s = this->slot(n);
    s->seq.store(2 * n - 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);  // SYNC POINT: odd mark visible before any payload word
    detail::StoreWords(&s->payload, &msg, sizeof(T));
    s->seq.store(2 * n, std::memory_order_release);  // SYNC POINT: payload before the even mark
    detail::LatestControl* c = this->control();
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);  // vDSO: no system call
    c->published_at_ns.store(static_cast<int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec,
                             std::memory_order_relaxed);
    c->published.store(n, std::memory_order_release);  // SYNC POINT: slot complete before it is announced
    c->wake_word.fetch_add(1, std::memory_order_release);
    if (c->waiters.load(std::memory_order_acquire) != 0) FutexWake(&c->wake_word, 1 << 30);
  }

  uint32_t writer_id_;
  uint64_t next_;
};

// A reader of a latest-value channel. Any number may exist, in any process. All methods are @realtime.
template <ShmMessage T>
class LatestReader : public LatestChannelBase<T> {
 public:
  LatestReader(const std::string& stack, const std::string& channel) : LatestChannelBase<T>(stack, channel) {}

  // Copies the newest complete message into *out. Returns false if nothing was ever written. Lock-free:
  // retries only while the writer laps this reader, which takes kSlots publications during one copy
  // (ReadNewest, the one seqlock read of every latest-value reader: ipc/latest_read.hpp).
  bool Read(T* out) const noexcept {
    return ReadNewest(this->segment_.body(), this->kLayout, out, sizeof(T)) != 0;
  }

  // Reads the newest message and classifies it against `now_ns` (same clock as the writer's stamps). *out is
  // written whenever data exists, fresh or not. kWriterGone is reported only for stale data, so a healthy
  // channel costs no system call; the liveness probe is kill(pid, 0). Fresh means -MaxClockSkewNs() <= age <=
  // max_age.
  Freshness Check(int64_t now_ns, int64_t max_age_ns, T* out) const noexcept {
    if (!Read(out)) return Freshness::kNoData;
    const int64_t age_ns = now_ns - out->header.stamp_ns;
    if (age_ns < -MaxClockSkewNs()) return Freshness::kAhead;
    if (age_ns <= max_age_ns) return Freshness::kFresh;
    return this->WriterAlive() ? Freshness::kStale : Freshness::kWriterGone;
  }

  // Sleeps until a message newer than `seen` (a published() value) arrives, or timeout. Returns the new count.
  uint64_t WaitForUpdate(uint64_t seen, int64_t timeout_ns) const noexcept {
    detail::LatestControl* c = this->control();
    const uint32_t word = c->wake_word.load(std::memory_order_acquire);
    uint64_t now = c->published.load(std::memory_order_acquire);
    if (now != seen) return now;
    c->waiters.fetch_add(1, std::memory_order_acq_rel);
    FutexWait(&c->wake_word, word, timeout_ns);
    c->waiters.fetch_sub(1, std::memory_order_acq_rel);
    return c->published.load(std::memory_order_acquire);
  }
};

}  // namespace locomanip::ipc
