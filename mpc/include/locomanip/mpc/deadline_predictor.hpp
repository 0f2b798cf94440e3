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
//            + finish (the time from the last iteration to the solve's return, learned from past solves as a
//              slowly decaying maximum).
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
  // Forgetting factor of the learned finish time per solve: a one-off stall fades over ~50 solves.
  static constexpr double kFinishDecay = 0.98;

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
    const double iteration = longest_ms_ > 0.0 ? longest_ms_ : previous_longest_ms_;
    return elapsed_ms + iteration + finish_ms_ > deadline_ms;
  }
  // After the solve returned, `total_ms` after it began (wall clock only; a modelled solve learns nothing).
  void EndSolve(double total_ms) noexcept {
    if (last_elapsed_ms_ < 0.0) return;
    finish_ms_ = std::max(total_ms - last_elapsed_ms_, kFinishDecay * finish_ms_);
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
};

}  // namespace locomanip::mpc
