// The periodic loop every control process runs: wait for the due time on its clock (wall: clock_nanosleep
// TIMER_ABSTIME; lockstep: its turn), run the body, account for overruns without losing phase, and feed the
// health record (heartbeat from inside the cycle, timing statistics).
//
// Phase: cycle k is due at round(k · period) + offset on the clock, a grid anchored at time 0 (offset 0
// unless a process asks for one), so processes of the same rate tick together and a 60 Hz loop does not drift
// by the rounding of 16.666… ms. An offset moves a wall-clock process off the instants everything else wakes
// at. When a body overruns past the next due time, the loop skips whole periods (counted in skipped_cycles,
// and the cycle in overruns) and resumes on the original grid.
#pragma once

#include <cmath>
#include <cstdint>

#include "daemon/runtime/clock.hpp"
#include "daemon/runtime/cycle_stats.hpp"
#include "daemon/runtime/health_publisher.hpp"

namespace locomanip::runtime {

enum class CycleAction : uint8_t { kContinue, kStop };

struct CycleInfo {
  int64_t due_ns;    // the grid time of this cycle
  int64_t now_ns;    // clock time at wake-up
  uint64_t index;    // cycles run so far (0-based)
  bool input_arrived = true;  // ArrivalLoop: false when the cycle's input did not come by its deadline
};

class PeriodicLoop {
 public:
  // period_ns may be fractional (1e9 / 60 for 60 Hz).
  // offset_ns: in [0, period_ns).
  PeriodicLoop(Clock& clock, double period_ns, HealthPublisher* health = nullptr, int64_t offset_ns = 0)
      : clock_(clock), period_ns_(period_ns), health_(health), offset_ns_(offset_ns) {}

  // Runs body(const CycleInfo&) -> CycleAction until it returns kStop, a stop is requested, or the lockstep master
  // stops the clock. Returns the reason the loop ended. @realtime (given a real-time body).
  template <class Body>
  WaitStatus Run(Body&& body) noexcept {
    uint64_t k = FirstGridIndexAtOrAfter(clock_.Now());
    for (;;) {
      const int64_t next = Due(k);
      const WaitStatus ws = clock_.WaitUntil(next);
      if (ws == WaitStatus::kInterrupted || ws == WaitStatus::kStopped) return ws;
      if (ws == WaitStatus::kEvicted) {  // stalled and evicted from the lockstep clock: re-join the grid
        ++evictions_;
        k = FirstGridIndexAtOrAfter(clock_.Now() + 1);
        continue;
      }
      const int64_t woke = clock_.Now();
      const int64_t exec_start = MonotonicNowNs();
      if (health_) health_->Beat();
      const CycleAction action = body(CycleInfo{next, woke, cycles_});
      ++cycles_;
      const int64_t exec_end = MonotonicNowNs();
      exec_.Add(static_cast<float>(exec_end - exec_start) * 1e-3f);
      late_.Add(static_cast<float>(woke - next) * 1e-3f);
      ++k;
      const int64_t now = clock_.Now();
      uint64_t skipped_now = 0;
      if (now >= Due(k)) {
        const uint64_t resume = FirstGridIndexAtOrAfter(now + 1);
        skipped_now = resume - k;
        skipped_ += skipped_now;
        k = resume;
        ++overruns_;
      }
      if (health_ && health_->timing())
        health_->timing()->OnCycle(next, woke, static_cast<double>(exec_end - exec_start) * 1e-3,
                                   skipped_now);
      if (health_) health_->MaybePublish(now, exec_, late_, cycles_, skipped_, overruns_);
      if (action == CycleAction::kStop) return WaitStatus::kOk;
    }
  }

  uint64_t cycles() const noexcept { return cycles_; }
  uint64_t skipped() const noexcept { return skipped_; }
  uint64_t overruns() const noexcept { return overruns_; }
  uint64_t evictions() const noexcept { return evictions_; }
  CycleStats& exec_stats() noexcept { return exec_; }

 private:
  int64_t Due(uint64_t k) const noexcept {
    return std::llround(static_cast<double>(k) * period_ns_) + offset_ns_;
  }
  uint64_t FirstGridIndexAtOrAfter(int64_t t) const noexcept {
    if (t <= offset_ns_) return 0;
    uint64_t k = static_cast<uint64_t>(std::ceil(static_cast<double>(t - offset_ns_) / period_ns_));
    while (k > 0 && Due(k - 1) >= t) --k;  // guard the rounding at the boundary
    while (Due(k) < t) ++k;
    return k;
  }

  Clock& clock_;
  double period_ns_;
  HealthPublisher* health_;
  int64_t offset_ns_;
  CycleStats exec_, late_;
  uint64_t cycles_ = 0, skipped_ = 0, overruns_ = 0, evictions_ = 0;
};

}  // namespace locomanip::runtime
