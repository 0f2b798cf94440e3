// The loop of a stage of the 500 Hz chain (Go2 driver → estimator → controller → Go2 driver): on the wall
// clock it follows its input's arrival (ArrivalLoop, daemon/runtime/arrival_loop.hpp), unless
// --follow-input=false puts it back on the fixed grid with the bounded in-cycle waits of chain_wait.hpp
// (ChainInput holds both waits of a stage's input); on the lockstep clock it always runs on the grid
// (PeriodicLoop), so simulated runs stay deterministic and bit-identical to the grid's.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <utility>

#include "daemon/runtime/arrival_loop.hpp"
#include "daemon/runtime/chain_wait.hpp"
#include "daemon/runtime/periodic_loop.hpp"
#include "daemon/runtime/process_context.hpp"

namespace locomanip::runtime {

struct ChainStageOptions {
  bool follow_input = true;
  double grace_us = 500;           // past the expected arrival (last input + period)
  double min_spacing_periods = 0;  // cycles start at least this many periods apart
};

// --follow-input, --input-grace-us. `what` names the input in the help text.
inline void AddChainStageOptions(CLI::App& app, ChainStageOptions& o, const std::string& what) {
  app.add_option("--follow-input", o.follow_input,
                 "wall clock: start each cycle when " + what +
                     " arrives (phase-locked chain, daemon/runtime/arrival_loop.hpp) rather than on the "
                     "fixed grid; ignored on the lockstep clock")
      ->default_val(o.follow_input);
  app.add_option("--input-grace-us", o.grace_us,
                 "with --follow-input: run the cycle without its input when it is this late (µs past "
                 "one period after the last one)")
      ->check(CLI::Range(0.0, 1e6))
      ->default_val(o.grace_us);
}

// Whether the stage's cycles follow its input (ArrivalLoop) rather than the grid.
inline bool FollowsInput(const ProcessContext& ctx, const ChainStageOptions& o) noexcept {
  return o.follow_input && !ctx.lockstep();
}

// The bound of the grid's in-cycle wait for this period's input (--chain-wait-us): zero when the stage
// follows its input (it already waited for it) and on the lockstep clock (simulated time must not depend on
// waits).
inline int64_t GridWaitNs(const ProcessContext& ctx, const ChainStageOptions& o,
                          double chain_wait_us) noexcept {
  return ctx.lockstep() || FollowsInput(ctx, o) ? 0 : static_cast<int64_t>(chain_wait_us * 1e3);
}

// The input a chain stage follows, read into *out, with both of its waits: ArrivalLoop's (the call operator,
// RunChainStage's `wait`) and the grid's bounded in-cycle one (WaitOnGrid). `is_new` says which message is
// one the stage has not used yet; it may read the stage's own state (the last sequence number it fused).
// @realtime.
template <ipc::ShmMessage T, class IsNew>
class ChainInput {
 public:
  ChainInput(const ipc::LatestReader<T>& reader, T* out, IsNew is_new, int64_t grid_wait_ns) noexcept
      : reader_(reader), out_(out), is_new_(std::move(is_new)), grid_wait_ns_(grid_wait_ns) {}

  Arrival operator()(int64_t earliest_ns, int64_t deadline_ns) noexcept {
    return WaitForArrival(reader_, out_, is_new_, earliest_ns, deadline_ns);
  }

  // On the grid: waits until due + the grid wait for the input of this period (the sample the Go2 driver
  // publishes in it, or the estimate made of it). Does nothing when the grid wait is zero.
  void WaitOnGrid(int64_t due_ns) noexcept {
    if (grid_wait_ns_ > 0) WaitForNewInput(reader_, out_, is_new_, due_ns + grid_wait_ns_);
  }

 private:
  const ipc::LatestReader<T>& reader_;
  T* out_;
  IsNew is_new_;
  int64_t grid_wait_ns_;
};

// Runs `body` until it stops: on the grid, or after wait(earliest_ns, deadline_ns) -> Arrival when the stage
// follows its input. @realtime (given a real-time wait and body).
template <class Wait, class Body>
WaitStatus RunChainStage(ProcessContext& ctx, const ChainStageOptions& o, HealthPublisher* health,
                         Wait&& wait, Body&& body) {
  if (!FollowsInput(ctx, o)) {
    PeriodicLoop loop(ctx.clock(), ctx.exact_period_ns(), health);
    return loop.Run(body);
  }
  const ArrivalTiming timing{ctx.exact_period_ns(),
                             static_cast<int64_t>(o.min_spacing_periods * ctx.exact_period_ns()),
                             static_cast<int64_t>(o.grace_us * 1e3)};
  ArrivalLoop loop(ctx.clock(), timing, health);
  return loop.Run(wait, body);
}

}  // namespace locomanip::runtime
