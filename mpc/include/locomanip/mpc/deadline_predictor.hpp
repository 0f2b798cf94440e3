// When an iterative NMPC solve must stop so that its plan is out before the deadline: the time cap of both
// solvers (Ipopt through the TNLP adapter, the Riccati interior point).
//
// The earlier cap (acados-style) predicted the next iteration's end as elapsed + elapsed / (iterations + 1),
// the average cost so far with the setup folded in, and nothing for the work after the last iteration. On the
// wall clock of the 2-core VM the kino-centroidal baseline then began a fourth Ipopt iteration at about
// 13.4 ms and ended at 16.4–17.4 ms against the 16.7 ms period: half of those solves were late (converged
// iterates thrown away) and each overran into the next cycle, which the periodic loop then skipped
// (tools/bench/README.md, "Lockstep vs wall"). This predictor counts what the next iteration can really cost
// and what follows it:
//   next_end = elapsed + longest iteration (this solve's, or the previous solve's before the first one)
//            + finish (the time from the last iteration to the solve's return: a running mean over past
//              solves, exponential with weight kFinishWeight)
// and the solver stops when next_end lies beyond the deadline less its margin (time_cap_margin_ms).
// The finish is a mean, not a maximum, on purpose: a first version kept a slowly decaying maximum, and one
// 20 ms stall of the VM then cut every following solve to a single iteration for about a second, so the
// plans went invalid and the robot fell (decomposition seeds 16 and 19 on the wall clock, 2026-12-24).
// With a time model (lockstep clock, SolveTimeModel) the next end is the model's own, constant + per
// iteration × (iterations + 1): the model has no finish time apart from its constant.
//
// RT class: trivially copyable; every call noexcept and allocation-free.
#pragma once

#include <algorithm>

#include "locomanip/mpc/solve_time_model.hpp"

namespace locomanip::mpc {

class DeadlinePredictor {
 public:
  // Weight of the newest solve in the running mean of the finish time: a one-off stall of S ms adds S / 10
  // to the next prediction and fades over ~20 solves.
  static constexpr double kFinishWeight = 0.1;

  // Before a solve.
  void BeginSolve() noexcept {
    previous_longest_ms_ = longest_ms_ > 0.0 ? longest_ms_ : previous_longest_ms_;
    longest_ms_ = 0.0;
    last_elapsed_ms_ = -1.0;
  }
  // At the end of iteration `iter` (0: after the setup, before any step), `elapsed_ms` since the solve began;
  // true when the next iteration would end after `deadline_ms`. `model` enabled: the modelled times decide.
  bool StopBeforeNext(double elapsed_ms, int iter, double deadline_ms, const SolveTimeModel& model) noexcept {
    if (model.enabled) return model.Ms(iter + 1) > deadline_ms;
    if (iter > 0 && last_elapsed_ms_ >= 0.0)
      longest_ms_ = std::max(longest_ms_, elapsed_ms - last_elapsed_ms_);
    last_elapsed_ms_ = elapsed_ms;
    // The first iteration always runs unless the deadline has already passed: a solve stopped before any
    // iteration measures none, so a single slow one (a stalled machine at start-up) would otherwise keep every
    // later solve at zero iterations for good (seen: the baseline on the wall clock, seed 17, 2026-12-24).
    if (iter == 0) return elapsed_ms > deadline_ms;
    const double iteration = longest_ms_ > 0.0 ? longest_ms_ : previous_longest_ms_;
    return elapsed_ms + iteration + finish_ms_ > deadline_ms;
  }
  // After the solve returned, `total_ms` after it began. A no-op unless this solve's time cap was judged on
  // measured times: with a time model, or without a deadline, StopBeforeNext recorded no elapsed time.
  void EndSolve(double total_ms) noexcept {
    if (last_elapsed_ms_ < 0.0) return;
    const double finish = std::max(0.0, total_ms - last_elapsed_ms_);
    finish_ms_ = have_finish_ ? finish_ms_ + kFinishWeight * (finish - finish_ms_) : finish;
    have_finish_ = true;
  }
  double finish_ms() const noexcept { return finish_ms_; }
  double longest_iteration_ms() const noexcept {
    return longest_ms_ > 0.0 ? longest_ms_ : previous_longest_ms_;
  }

 private:
  double longest_ms_ = 0.0;           // this solve's longest iteration so far
  double previous_longest_ms_ = 0.0;  // the last solve's longest iteration
  double last_elapsed_ms_ = -1.0;     // elapsed at the last StopBeforeNext of this solve (−1: none)
  double finish_ms_ = 0.0;
  bool have_finish_ = false;
};

}  // namespace locomanip::mpc
