// The stack's e-stop latch: the e-stop path that needs no supervisor (issue #19 point 1). One shared-memory
// segment
// `/locomanip.<stack>.estop` holding a latched word that any process may set — `locomanip damp`, the
// joystick's and the Go2 remote's e-stop buttons — and only `locomanip clear` releases. Both drivers' output
// gates (and the WBC's) read it every cycle (drivers/common/output_gate.hpp): while it is engaged the legs
// damp and the arm holds, whatever the supervisor is doing (running, stopped by SIGSTOP, hung in a handler,
// crashed, not started). The supervisor reads it too: it goes to DAMPING and refuses `clear` while the latch
// is engaged.
//
// The segment is opened or created by whoever comes first (the supervisor at start-up, a driver, `damp`). It
// has no single writer: every field is an atomic, set with one store each, and `engaged` last, so a reader
// that sees it engaged sees who engaged it. The supervisor claims the segment's writer role only as a
// liveness marker (so that another instance's start-up does not reclaim it as stale). A latch left without a
// live supervisor (a crash, or `damp` with no stack running) is reclaimed by the next supervisor's start-up,
// which releases it: that supervisor starts in STANDBY, which commands nothing until an operator arms it.
//
// RT class: construction is setup (throws ipc::Error); Engage, Release and the readers are noexcept,
// lock-free and allocation-free.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "ipc/segment.hpp"

namespace locomanip::ipc {

enum class EStopSource : uint32_t {
  kNone = 0,
  kCli = 1,
  kJoystick = 2,
  kRemote = 3,
  kSupervisor = 4,
  kTest = 5
};
const char* ToString(EStopSource s) noexcept;

struct alignas(kCacheLine) EStopLatchBody {
  std::atomic<uint32_t> engaged;        // 1 while latched
  std::atomic<uint32_t> source;         // EStopSource of the last engage
  std::atomic<int32_t> engaged_by_pid;  // the process that engaged it last
  std::atomic<uint32_t> reserved;
  std::atomic<int64_t> engaged_at_ns;  // CLOCK_MONOTONIC of the last engage
  std::atomic<uint64_t> engages;       // engages since the segment was created
  std::atomic<uint64_t> releases;
};
static_assert(sizeof(EStopLatchBody) == 64);
static_assert(std::atomic<uint32_t>::is_always_lock_free && std::atomic<int64_t>::is_always_lock_free);

SegmentSpec EStopLatchSpec();

class EStopLatch {
 public:
  // Opens or creates the stack's latch (released when created). Throws ipc::Error on a mismatching segment.
  explicit EStopLatch(const std::string& stack);

  void Engage(EStopSource source) noexcept;
  void Release() noexcept;
  bool engaged() const noexcept { return body()->engaged.load(std::memory_order_acquire) != 0; }
  EStopSource source() const noexcept {
    return static_cast<EStopSource>(body()->source.load(std::memory_order_acquire));
  }
  int32_t engaged_by_pid() const noexcept { return body()->engaged_by_pid.load(std::memory_order_acquire); }
  int64_t engaged_at_ns() const noexcept { return body()->engaged_at_ns.load(std::memory_order_acquire); }
  uint64_t engages() const noexcept { return body()->engages.load(std::memory_order_acquire); }
  // The supervisor's liveness marker (see above).
  void ClaimOwnership() { segment_.ClaimWriter(); }

 private:
  EStopLatchBody* body() const noexcept { return reinterpret_cast<EStopLatchBody*>(segment_.body()); }
  SharedSegment segment_;
};

}  // namespace locomanip::ipc
