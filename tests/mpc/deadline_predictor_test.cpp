// DeadlinePredictor (mpc/deadline_predictor.hpp): the solvers' time cap counts the longest iteration and the
// learned time after the last one, so a solve that would end past its deadline stops one iteration earlier.
#include <gtest/gtest.h>

#include <cmath>

#include "locomanip/mpc/deadline_predictor.hpp"

namespace locomanip::mpc {
namespace {

constexpr double kDeadline = 1000.0 / 60.0;  // 16.67 ms

// One wall-clock solve: setup `setup_ms`, then iterations of `iteration_ms`, `finish_ms` after the last one.
// Returns the iterations it ran before the predictor stopped it (or `max_iter`).
int RunSolve(DeadlinePredictor& p, double setup_ms, double iteration_ms, double finish_ms,
             int max_iter = 10) {
  const SolveTimeModel wall;  // disabled: measured times
  p.BeginSolve();
  int iter = 0;
  double elapsed = setup_ms;
  // As Ipopt's intermediate callback: asked after every iteration, the last one included.
  while (!p.StopBeforeNext(elapsed, iter, kDeadline, wall) && iter < max_iter) {
    ++iter;
    elapsed += iteration_ms;
  }
  p.EndSolve(elapsed + finish_ms);
  return iter;
}

TEST(DeadlinePredictor, StopsBeforeAnIterationWhoseEndAndFinishWouldMissTheDeadline) {
  // The measured case of the baseline on the 2-core VM: 4.2 ms setup, 3.0 ms iterations, 0.5 ms after the
  // last.
  DeadlinePredictor p;
  RunSolve(p, 4.2, 3.0, 0.5);
  EXPECT_NEAR(p.finish_ms(), 0.5, 1e-12);  // the first solve sets the mean
  EXPECT_NEAR(p.longest_iteration_ms(), 3.0, 1e-12);
  // After 3 iterations elapsed = 13.2 ms; a 4th would end at 16.2 + 0.5 = 16.7 ms > 16.67 ms: stop at 3. The
  // average-cost rule (13.2 + 13.2 / 4 = 16.5 ms) went on and ended late.
  EXPECT_EQ(RunSolve(p, 4.2, 3.0, 0.5), 3);
  const double average_rule_next_end = 13.2 + 13.2 / 4.0;
  EXPECT_LT(average_rule_next_end, kDeadline);
  // With room for it, the 4th iteration runs.
  EXPECT_EQ(RunSolve(p, 3.0, 3.0, 0.5), 4);  // 12 + 3 + 0.5 = 15.5 ms
}

TEST(DeadlinePredictor, TheFirstIterationAlwaysRunsSoOneSlowSolveCannotLatchTheCapAtZero) {
  DeadlinePredictor p;
  // A start-up solve on a stalled machine: 20 ms iterations.
  RunSolve(p, 2.0, 20.0, 0.0, 1);
  EXPECT_NEAR(p.longest_iteration_ms(), 20.0, 1e-12);
  // The next solve on a quiet machine still runs its first iteration (predicted from the last solve it would
  // have ended at 22 ms and never started: the cap latched at zero iterations), measures 3 ms, and goes on.
  EXPECT_EQ(RunSolve(p, 2.0, 3.0, 0.0), 4);  // 2 + 4 · 3 = 14 ms; a 5th would end at 17 ms
  EXPECT_NEAR(p.longest_iteration_ms(), 3.0, 1e-12);
  // Only a setup that has already passed the deadline stops before any iteration.
  EXPECT_EQ(RunSolve(p, 17.0, 3.0, 0.0), 0);
}

TEST(DeadlinePredictor, TheFinishIsARunningMeanSoOneStallDoesNotCutTheFollowingSolves) {
  // The decomposition NMPC on the VM: 0.1 ms setup, 0.13 ms iterations, 0.05 ms after the last; 20 at most.
  DeadlinePredictor p;
  for (int i = 0; i < 20; ++i) EXPECT_EQ(RunSolve(p, 0.1, 0.13, 0.05, 20), 20);
  // One solve is preempted for 20 ms after its last iteration (the VM stalls like that a few times a run).
  RunSolve(p, 0.1, 0.13, 20.0, 20);
  EXPECT_LT(p.finish_ms(), 2.2);  // 0.05 + 0.1 · (20 − 0.05)
  // The next solve still runs all its iterations: a decaying maximum (the first version) cut it, and every
  // solve for about a second after, to one iteration, whose iterate was invalid.
  EXPECT_EQ(RunSolve(p, 0.1, 0.13, 0.05, 20), 20);
  for (int i = 0; i < 100; ++i) RunSolve(p, 0.1, 0.13, 0.05, 20);  // the stall's share: 20 · 0.9^101 ms
  EXPECT_NEAR(p.finish_ms(), 0.05, 0.001);
}

TEST(DeadlinePredictor, WithATimeModelTheModelledEndDecidesAndNothingIsLearned) {
  DeadlinePredictor p;
  SolveTimeModel model;
  model.enabled = true;
  model.constant_ms = 0.79;
  model.per_iteration_ms = 3.97;
  p.BeginSolve();
  EXPECT_FALSE(p.StopBeforeNext(123.0, 2, kDeadline, model));  // 0.79 + 3 · 3.97 = 12.7 ms: go on
  EXPECT_TRUE(p.StopBeforeNext(0.0, 3, kDeadline, model));     // 0.79 + 4 · 3.97 = 16.67 ms > 16.667: stop
  p.EndSolve(999.0);
  EXPECT_EQ(p.finish_ms(), 0.0);
}

}  // namespace
}  // namespace locomanip::mpc
