// WarmStartChain (mpc/process/nmpc_process_io.hpp): the warm start of a solve is the newest valid solution
// shifted by the sampling intervals that have passed since its measurement — one per cycle when every cycle
// solves, two after a cycle an overrun skipped, none past a horizon.
#include <gtest/gtest.h>

#include <limits>

#include "mpc/process/nmpc_process_io.hpp"

namespace locomanip::mpc {
namespace {

constexpr double kTs = 1.0 / 60.0;

Dims SmallDims() {
  Dims d;
  d.N = 4;
  d.nx = 2;
  d.nu = 1;
  d.n_dyn = 2;
  d.n_hol = 0;
  d.n_fric = 1;
  return d;
}

// A valid solution whose stage k carries the value `base + k` in every entry of x_k and u_k.
Solution Stamped(const Dims& d, double base) {
  Solution s(d);
  for (int k = 0; k <= d.N; ++k) {
    s.z.segment(d.x_offset(k), d.nx).setConstant(base + k);
    if (k < d.N) s.z.segment(d.u_offset(k), d.nu).setConstant(base + k);
  }
  s.has_duals = true;
  s.info.valid = true;
  return s;
}

double FirstState(const Dims& d, const Solution& s) {
  return s.z(d.x_offset(0));
}

TEST(WarmStartChain, ColdUntilAValidSolutionThenShiftedByTheIntervalsElapsed) {
  const Dims d = SmallDims();
  WarmStartChain chain(d, kTs);
  EXPECT_EQ(chain.WarmFor(0.0), nullptr);
  chain.Advance(Stamped(d, 100.0), /*valid=*/true, 0.0);

  const Solution* one = chain.WarmFor(kTs);  // the next cycle: x_0 ← x_1
  ASSERT_NE(one, nullptr);
  EXPECT_EQ(chain.last_shift(), 1);
  EXPECT_DOUBLE_EQ(FirstState(d, *one), 101.0);

  // An overrun skipped a cycle: the next solve is two intervals after the newest valid one.
  const Solution* two = chain.WarmFor(2 * kTs + 0.2e-3);  // a little wall-clock jitter rounds away
  ASSERT_NE(two, nullptr);
  EXPECT_EQ(chain.last_shift(), 2);
  EXPECT_DOUBLE_EQ(FirstState(d, *two), 102.0);
  EXPECT_DOUBLE_EQ(two->z(d.x_offset(d.N)), 104.0);  // the tail repeats the last state
  EXPECT_TRUE(two->info.valid);
}

TEST(WarmStartChain, AnInvalidSolveKeepsTheNewestValidOneAlignedWithTime) {
  const Dims d = SmallDims();
  WarmStartChain chain(d, kTs);
  chain.Advance(Stamped(d, 10.0), true, 1.0);
  chain.Advance(Stamped(d, 999.0), /*valid=*/false, 1.0 + kTs);  // never seeds a solve
  const Solution* w = chain.WarmFor(1.0 + 2 * kTs);
  ASSERT_NE(w, nullptr);
  EXPECT_DOUBLE_EQ(FirstState(d, *w), 12.0);
}

TEST(WarmStartChain, OlderThanAHorizonOrFromTheSameInstantIsACold) {
  const Dims d = SmallDims();
  WarmStartChain chain(d, kTs);
  chain.Advance(Stamped(d, 0.0), true, 5.0);
  EXPECT_NE(chain.WarmFor(5.0 + d.N * kTs), nullptr);  // a whole horizon: every stage the repeated tail
  EXPECT_EQ(chain.last_shift(), d.N);
  EXPECT_EQ(chain.WarmFor(5.0 + (d.N + 1) * kTs), nullptr);
  EXPECT_EQ(chain.last_shift(), 0);
  EXPECT_EQ(chain.WarmFor(5.0), nullptr);        // no interval has passed: nothing to shift by
  EXPECT_EQ(chain.WarmFor(5.0 - kTs), nullptr);  // a measurement older than the solution
}

// Real-time iterations: an invalid iterate seeds the next solve, marked as a continued iterate (which the
// solvers accept as a warm start although it is not valid); a non-finite one never does; a valid one clears
// the mark.
TEST(WarmStartChain, UnderNewestIterateAnInvalidFiniteIterateSeedsTheNextSolve) {
  const Dims d = SmallDims();
  WarmStartChain chain(d, kTs, WarmStartSource::kNewestIterate);
  chain.Advance(Stamped(d, 10.0), true, 1.0);
  Solution invalid = Stamped(d, 50.0);
  invalid.info.valid = false;
  chain.Advance(invalid, /*valid=*/false, 1.0 + kTs);
  const Solution* w = chain.WarmFor(1.0 + 2 * kTs);
  ASSERT_NE(w, nullptr);
  EXPECT_DOUBLE_EQ(FirstState(d, *w), 51.0);
  EXPECT_TRUE(w->continued_iterate);
  EXPECT_FALSE(w->info.valid);
  EXPECT_TRUE(UsableWarmStart(w));

  Solution broken = Stamped(d, 70.0);
  broken.z(0) = std::numeric_limits<double>::quiet_NaN();
  chain.Advance(broken, false, 1.0 + 2 * kTs);  // not finite: the previous seed stays
  w = chain.WarmFor(1.0 + 3 * kTs);
  ASSERT_NE(w, nullptr);
  EXPECT_DOUBLE_EQ(FirstState(d, *w), 52.0);

  chain.Advance(Stamped(d, 90.0), true, 1.0 + 3 * kTs);
  w = chain.WarmFor(1.0 + 4 * kTs);
  ASSERT_NE(w, nullptr);
  EXPECT_FALSE(w->continued_iterate);
  EXPECT_TRUE(UsableWarmStart(w));

  // Under the default source the same invalid iterate is not a seed, and an invalid solution that is no
  // continued iterate is no usable warm start.
  WarmStartChain valid_only(d, kTs);
  valid_only.Advance(invalid, false, 1.0);
  EXPECT_EQ(valid_only.WarmFor(1.0 + kTs), nullptr);
  EXPECT_FALSE(UsableWarmStart(&invalid));
}

}  // namespace
}  // namespace locomanip::mpc
