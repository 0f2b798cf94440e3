// The 500 Hz chain within one period on the wall clock: the Go2 driver publishes go2.state, the estimator
// turns it into an estimate, the controller into go2.command, and the driver writes the LowCmd that answers
// it — all in the same 2 ms period, instead of one period per stage.
//
// Why: the stages tick together on the same grid (periodic_loop.hpp), so without waiting each one reads what
// the stage before published in the *previous* period, and a LowState was answered 2–4 ms after it arrived
// (measured by `locomanip bench rt`, 2026-12-24: p50 2.9 ms). Each stage therefore waits, at its due time and
// bounded, for its input of this period: the estimator for a go2.state it has not fused, the controller for
// an estimate from the newest go2.state, the driver for the command that answers the go2.state it just
// published. A stage whose input does not come in time goes on with what it has (the behaviour before), so a
// dead or late stage costs at most the bound, never a cycle. The bounds are deadlines after the cycle's due
// time (estimator +0.5 ms, controller +0.8 ms, driver +1.0 ms by default: --chain-wait-us), not after the
// wake-up: a stage woken late by a loaded machine waits less or not at all, so waiting never pushes a cycle
// past its period (seen before this rule, at load ≈ 4 without real-time priorities: the Go2 driver's body
// grew to a period and its rate fell to 354 Hz). Measured after (same bench, 15 s, no load): the
// go2.state → LowCmd path p50 225 µs, p99 350 µs. What remains of the LowState → LowCmd figure is the
// sample's wait in the driver's DDS reader until its cycle takes it (p50 0.84 ms against the simulator's 1
// kHz): the driver's grid is not locked to the robot's publication phase.
//
// Follow-up (2026-12-25): the waits above are bounded after a grid time, and the grid is not the robot's.
// With --follow-input (the default on the wall clock, daemon/runtime/chain_stage.hpp) each stage's cycle
// instead starts when its input arrives (daemon/runtime/arrival_loop.hpp); WaitForArrival below is that
// loop's wait for a shared-memory input, and only the driver still waits inside its cycle, for the command
// that answers the state it published (bounded after the state's arrival).
//
// On the lockstep clock nothing waits: the clock already runs the stages of an instant in rank order, and
// simulated time must not depend on wall-clock waits (the callers pass a zero bound there).
//
// RT class: @realtime (futex wait with a timeout; no allocation).
#pragma once

#include <cstdint>
#include <utility>

#include "daemon/runtime/arrival_loop.hpp"
#include "daemon/runtime/clock.hpp"
#include "ipc/latest_channel.hpp"

namespace locomanip::runtime {

// ArrivalLoop's wait for a shared-memory input: reads `reader` into *out until is_new(*out) holds at or
// after `earliest_ns`, or the monotonic clock passes `deadline_ns` (or a stop is requested). An input that
// is published before `earliest_ns` waits for it. The input's time is when its writer announced it
// (LatestReader::published_at_ns, this host's monotonic clock, the wall clock's), so the loop's woke − due is
// this stage's own wake-up latency.
template <ipc::ShmMessage T, class IsNew>
Arrival WaitForArrival(const ipc::LatestReader<T>& reader, T* out, IsNew&& is_new, int64_t earliest_ns,
                       int64_t deadline_ns) noexcept {
  for (;;) {
    const uint64_t seen = reader.published();
    const int64_t now = MonotonicNowNs();
    if (now >= earliest_ns && reader.Read(out) && is_new(*out)) return {true, reader.published_at_ns()};
    if (now >= deadline_ns || StopRequested().load()) return {false, now};
    reader.WaitForUpdate(seen, (now < earliest_ns ? earliest_ns : deadline_ns) - now);
  }
}

// The grid's bounded in-cycle wait: reads `reader` into *out until is_new(*out) holds or the monotonic clock
// passes `deadline_ns` (or a stop is requested), sleeping on the channel's futex in between. Returns whether
// a new message was read (*out holds the newest either way, if any was ever written). WaitForArrival with no
// earliest time.
template <ipc::ShmMessage T, class IsNew>
bool WaitForNewInput(const ipc::LatestReader<T>& reader, T* out, IsNew&& is_new,
                     int64_t deadline_ns) noexcept {
  return WaitForArrival(reader, out, std::forward<IsNew>(is_new), INT64_MIN, deadline_ns).arrived;
}

}  // namespace locomanip::runtime
