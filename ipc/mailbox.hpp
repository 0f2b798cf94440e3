// Request mailbox: many clients (e.g. `locomanip arm` invocations) post requests to one server (the
// supervisor) and wait for its answer, without any lock. A fixed array of slots, each a small state machine:
//
//   kFree --client CAS--> kClaimed --client writes request--> kPosted --server--> kAnswered --client--> kFree
//
// The slot's 32-bit state word holds (client pid << 2) | phase, so claiming a slot and recording who claimed
// it is one CAS. A client killed between claim and free leaves its slot non-free; the server frees slots
// whose client pid is dead, so a crash never exhausts the mailbox. The request and reply payloads are plain
// structs.
//
// A call never waits beyond its timeout, not even when the server has claimed the request and then stops
// (SIGSTOP, a hang in its handler): the client marks the slot abandoned and returns; the server frees an
// abandoned slot after answering it. The two sides decide with seq_cst stores and loads (the client:
// abandoned, then the state; the server: the state, then abandoned), so at least one of them sees the other's
// write, and each frees the slot with a CAS from the exact answered word, so it is freed once and a later
// claim is never overwritten.
#pragma once

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <thread>

#include "ipc/futex.hpp"
#include "ipc/message.hpp"
#include "ipc/segment.hpp"
#include "ipc/word_copy.hpp"

namespace locomanip::ipc {

inline constexpr uint32_t kMailboxSlots = 8;

namespace detail {
enum MailboxPhase : uint32_t { kFree = 0, kClaimed = 1, kPosted = 2, kAnswered = 3 };
constexpr uint32_t MailboxWord(uint32_t pid, MailboxPhase phase) { return (pid << 2) | phase; }
constexpr MailboxPhase PhaseOf(uint32_t word) { return static_cast<MailboxPhase>(word & 3u); }
constexpr int32_t PidOf(uint32_t word) { return static_cast<int32_t>(word >> 2); }
static_assert(MailboxWord(4194304, kAnswered) >> 2 == 4194304, "Linux pid_max (2^22) must fit in 30 bits");

template <class Req, class Rep>
struct alignas(kCacheLine) MailboxSlot {
  std::atomic<uint32_t> state;      // MailboxWord(pid, phase); also the futex word the client sleeps on
  std::atomic<uint32_t> abandoned;  // 1: the client gave up after the server claimed the request
  Req request;
  Rep reply;
};
struct alignas(kCacheLine) MailboxControl {
  std::atomic<uint32_t> posted_word;  // server sleeps on it
  std::atomic<uint32_t> pad;
};
}  // namespace detail

template <ShmMessage Req, ShmMessage Rep>
SegmentSpec MailboxSpec(const std::string& channel) {
  return SegmentSpec{channel,
                     SegmentKind::kMailbox,
                     Fnv1aU64(LayoutHash<Rep>(), LayoutHash<Req>()),
                     static_cast<uint32_t>(sizeof(Req)),
                     kMailboxSlots,
                     sizeof(SegmentHeader) + sizeof(detail::MailboxControl) +
                         kMailboxSlots * sizeof(detail::MailboxSlot<Req, Rep>),
                     std::string(Req::kTypeName) + "/" + Rep::kTypeName};
}

template <ShmMessage Req, ShmMessage Rep>
class Mailbox {
 public:
  Mailbox(const std::string& stack, const std::string& channel)
      : segment_(SharedSegment::OpenOrCreate(stack, MailboxSpec<Req, Rep>(channel))) {}

  // Client side (not real-time): posts `request` and waits up to `timeout` for the reply.
  std::optional<Rep> Call(Req request, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    const uint32_t me = static_cast<uint32_t>(::getpid());
    Slot* s = nullptr;
    while (s == nullptr) {
      for (uint32_t i = 0; i < kMailboxSlots && s == nullptr; ++i) {
        uint32_t expected = detail::kFree;
        if (slots()[i].state.compare_exchange_strong(expected, detail::MailboxWord(me, detail::kClaimed),
                                                     std::memory_order_acq_rel))
          s = &slots()[i];
      }
      if (s == nullptr) {
        if (std::chrono::steady_clock::now() > deadline) return std::nullopt;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    }
    s->abandoned.store(0, std::memory_order_relaxed);  // ours alone until posted
    request.header.seq = ++calls_;
    request.header.writer_id = static_cast<uint32_t>(::getpid());
    request.header.version = Req::kVersion;
    s->request = request;
    // SYNC POINT: request before the kPosted phase.
    s->state.store(detail::MailboxWord(me, detail::kPosted), std::memory_order_release);
    control()->posted_word.fetch_add(1, std::memory_order_release);
    FutexWake(&control()->posted_word, 1);
    for (;;) {
      uint32_t st = s->state.load(std::memory_order_acquire);
      if (detail::PhaseOf(st) == detail::kAnswered) break;
      const auto now = std::chrono::steady_clock::now();
      if (now > deadline) {
        // Take the request back only if the server has not picked it up; if it has, wait for its answer (the
        // server never blocks between claim and answer).
        uint32_t posted = detail::MailboxWord(me, detail::kPosted);
        if (s->state.compare_exchange_strong(posted, detail::kFree, std::memory_order_acq_rel)) return std::nullopt;
        // The server holds it: leave it to the server, unless the answer is there after all.
        s->abandoned.store(1, std::memory_order_seq_cst);
        uint32_t answered = detail::MailboxWord(me, detail::kAnswered);
        if (s->state.load(std::memory_order_seq_cst) == answered &&
            s->state.compare_exchange_strong(answered, detail::MailboxWord(me, detail::kClaimed),
                                             std::memory_order_acq_rel))
          break;  // taken back before the server freed it: the reply is ours
        return std::nullopt;
      }
      FutexWait(&s->state, st, std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - now).count());
    }
    Rep reply = s->reply;
    s->state.store(detail::kFree, std::memory_order_release);
    return reply;
  }

  // Server side, real-time friendly: answers every posted request through `handle(const Req&) -> Rep`, frees
  // slots of dead clients. Returns the number of requests handled. No allocation, no blocking.
  template <class Handler>
  int Serve(Handler&& handle) noexcept {
    int handled = 0;
    for (uint32_t i = 0; i < kMailboxSlots; ++i) {
      Slot& s = slots()[i];
      uint32_t st = s.state.load(std::memory_order_acquire);
      const uint32_t client = static_cast<uint32_t>(detail::PidOf(st));
      if (detail::PhaseOf(st) == detail::kPosted) {
        // Move the request to kClaimed so a client timing out concurrently cannot take it back under us.
        if (!s.state.compare_exchange_strong(st, detail::MailboxWord(client, detail::kClaimed),
                                             std::memory_order_acq_rel))
          continue;
        s.reply = handle(s.request);
        // SYNC POINT: reply before the kAnswered phase.
        s.state.store(detail::MailboxWord(client, detail::kAnswered), std::memory_order_seq_cst);
        FutexWake(&s.state, 1);
        if (s.abandoned.load(std::memory_order_seq_cst) != 0) {  // nobody will read it: free it (once)
          uint32_t answered = detail::MailboxWord(client, detail::kAnswered);
          s.state.compare_exchange_strong(answered, detail::kFree, std::memory_order_acq_rel);
        }
        ++handled;
      } else if (st != detail::kFree && !ProcessAlive(detail::PidOf(st))) {
        s.state.compare_exchange_strong(st, detail::kFree, std::memory_order_acq_rel);
      }
    }
    return handled;
  }

  // Slots no client holds (diagnostics and tests: a call that timed out must give its slot back).
  uint32_t FreeSlots() const noexcept {
    uint32_t n = 0;
    for (uint32_t i = 0; i < kMailboxSlots; ++i)
      n += slots()[i].state.load(std::memory_order_acquire) == detail::kFree ? 1u : 0u;
    return n;
  }

  // Server side: sleeps until a client posts, or timeout.
  void WaitForRequest(int64_t timeout_ns) noexcept {
    const uint32_t word = control()->posted_word.load(std::memory_order_acquire);
    for (uint32_t i = 0; i < kMailboxSlots; ++i)
      if (detail::PhaseOf(slots()[i].state.load(std::memory_order_acquire)) == detail::kPosted) return;
    FutexWait(&control()->posted_word, word, timeout_ns);
  }

 private:
  using Slot = detail::MailboxSlot<Req, Rep>;
  detail::MailboxControl* control() const noexcept {
    return reinterpret_cast<detail::MailboxControl*>(segment_.body());
  }
  Slot* slots() const noexcept { return reinterpret_cast<Slot*>(segment_.body() + sizeof(detail::MailboxControl)); }
  SharedSegment segment_;
  uint64_t calls_ = 0;
};

}  // namespace locomanip::ipc
