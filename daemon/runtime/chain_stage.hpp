// The loop of a stage of the 500 Hz chain (Go2 driver → estimator → controller → Go2 driver): on the wall
// clock it follows its input's arrival (ArrivalLoop, daemon/runtime/arrival_loop.hpp), unless
// --follow-input=false puts it back on the fixed grid with the bounded in-cycle waits of chain_wait.hpp; on
// the lockstep clock it always runs on the grid (PeriodicLoop), so simulated runs stay deterministic and
// bit-identical to the grid's.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>

#include "daemon/runtime/arrival_loop.hpp"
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
