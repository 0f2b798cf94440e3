// The loop of a chain stage on the wall clock, phase-locked to its input: each cycle starts when the input it
// answers arrives, not at a fixed grid time. The Go2 driver follows the robot's LowState, the estimator the
// driver's go2.state, the controller the estimate (daemon/runtime/chain_stage.hpp picks this loop or
// PeriodicLoop).
//
// Why: on the fixed 500 Hz grid a LowState waited in the driver's DDS reader until the next grid time, up to
// a whole period, because the robot publishes on its own clock. Measured by `locomanip bench rt` (300 s,
// stress-ng cpu, 2026-12-24): the sample's age when the driver took it was p99 707 µs, and LowState → LowCmd
// p99 1060 µs against the 1 ms goal. Following arrival, the age at take is the DDS delivery and one wake-up.
//
// The rules of one cycle, times on the loop's clock:
//   - it starts at the first input that arrives at or after `earliest` = the last cycle's start + min_spacing
//     (a faster source, such as the simulator's 1 kHz LowState, is decimated to the stage's rate; inputs that
//     come before `earliest` are the wait function's to keep or drop);
//   - if none has come by `deadline` = the expected arrival (the last triggered cycle's start + period) +
//     grace, the cycle runs without one (CycleInfo::input_arrived false; counted in timeouts() once an input
//     has ever come): a stage whose input stops still runs at its rate, so its damping, freshness checks and
//     heartbeat go on. Timed-out cycles keep the rhythm (the next deadline is one period later), and the
//     cycle after a timeout takes the next input at once, without the minimum spacing. Why: with the spacing
//     after a timeout, a 1 kHz source whose samples arrive just after each deadline (the source's phase
//     there) was never caught again; measured before this rule, 15 % of the driver's cycles timed out and
//     answered a 1 ms old sample (`locomanip bench rt --quick`, 2026-12-25);
//   - due = the input's own time (its publication or, for DDS, its source time when on this host's clock),
//     so woke − due is the wake-up latency after the input, and the cycle is a miss (an overrun) when its
//     body ends after due + period, counted with the periods skipped, as PeriodicLoop counts them.
//
// The wait function, wait(earliest_ns, deadline_ns) -> Arrival, blocks on the input (a futex, a DDS
// waitset) until an input at or after `earliest` or the deadline; it must return by the deadline (plus its
// own wake-up) and when a stop is requested.
//
// Wall clock only: on the lockstep clock the stages run in rank order on the grid, and the waits here are
// wall-time waits that simulated time must not depend on.
//
// RT class: @realtime given a real-time wait and body (no allocation, no locks).
#pragma once

#include <algorithm>
#include <cstdint>

#include "daemon/runtime/clock.hpp"
#include "daemon/runtime/cycle_stats.hpp"
#include "daemon/runtime/health_publisher.hpp"
#include "daemon/runtime/periodic_loop.hpp"

namespace locomanip::runtime {

// What a wait for the input returned: whether an input arrived, and its time (on the loop's clock).
struct Arrival {
  bool arrived = false;
  int64_t input_ns = 0;
};

struct ArrivalTiming {
  double period_ns = 2e6;
  int64_t min_spacing_ns = 0;  // cycles start at least this far apart (0: every input starts one)
  int64_t grace_ns = 500'000;  // how long past the expected arrival a cycle waits for its input
};

class ArrivalLoop {
 public:
  ArrivalLoop(Clock& clock, ArrivalTiming timing, HealthPublisher* health = nullptr)
      : clock_(clock), timing_(timing), health_(health) {}

  // Runs body(const CycleInfo&) -> CycleAction, each cycle after wait(earliest_ns, deadline_ns) -> Arrival,
  // until the body returns kStop or a stop is requested. @realtime (given a real-time wait and body).
  template <class Wait, class Body>
  WaitStatus Run(Wait&& wait, Body&& body) noexcept {
    const int64_t period = Period();
    int64_t last_start = clock_.Now();
    int64_t expected = last_start + period;
    bool spaced = false;     // the last cycle had its input: the next one keeps the minimum spacing
    bool had_input = false;  // an input has come since the loop started
    for (;;) {
      if (StopRequested().load()) return WaitStatus::kInterrupted;
      const int64_t deadline = expected + timing_.grace_ns;
      const Arrival a = wait(spaced ? last_start + timing_.min_spacing_ns : last_start, deadline);
      const bool timed_out = !a.arrived && had_input;
      had_input |= a.arrived;
      spaced = a.arrived;
      if (StopRequested().load()) return WaitStatus::kInterrupted;
      const int64_t woke = clock_.Now();
      // The input came after the last cycle started (it would have been that cycle's otherwise; the first
      // cycle's may be older, from before the loop), and not after the wake-up (a time from another clock,
      // such as a foreign DDS source's, counts as now).
      const int64_t due = a.arrived ? std::clamp(a.input_ns, std::min(last_start, woke), woke) : deadline;
      const int64_t exec_start = MonotonicNowNs();
      if (health_) health_->Beat();
      const CycleAction action = body(CycleInfo{due, woke, cycles_, a.arrived});
      ++cycles_;
      if (timed_out) ++timeouts_;
      const int64_t exec_end = MonotonicNowNs();
      exec_.Add(static_cast<float>(exec_end - exec_start) * 1e-3f);
      late_.Add(static_cast<float>(woke - due) * 1e-3f);
      last_start = woke;
      // The expected arrival follows the observed one (the wake-up), not the input's own time: a DDS source
      // time precedes the arrival by the delivery.
      expected = (a.arrived ? woke : expected) + period;
      const int64_t now = clock_.Now();
      uint64_t skipped_now = 0;
      if (now >= due + period) {  // the body ended after the next cycle's time: a miss
        skipped_now = static_cast<uint64_t>((now - due) / period);
        skipped_ += skipped_now;
        ++overruns_;
        while (expected + timing_.grace_ns <= now) expected += period;
      }
      if (health_ && health_->timing())
        health_->timing()->OnCycle(due, woke, static_cast<double>(exec_end - exec_start) * 1e-3, skipped_now,
                                   timed_out);
      if (health_) health_->MaybePublish(now, exec_, late_, cycles_, skipped_, overruns_);
      if (action == CycleAction::kStop) return WaitStatus::kOk;
    }
  }

  uint64_t cycles() const noexcept { return cycles_; }
  uint64_t timeouts() const noexcept { return timeouts_; }
  uint64_t skipped() const noexcept { return skipped_; }
  uint64_t overruns() const noexcept { return overruns_; }

 private:
  int64_t Period() const noexcept { return std::max<int64_t>(1, static_cast<int64_t>(timing_.period_ns)); }

  Clock& clock_;
  ArrivalTiming timing_;
  HealthPublisher* health_;
  CycleStats exec_, late_;
  uint64_t cycles_ = 0, timeouts_ = 0, skipped_ = 0, overruns_ = 0;
};

}  // namespace locomanip::runtime
