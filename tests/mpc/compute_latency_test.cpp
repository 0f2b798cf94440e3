// Compute latency as the lockstep world models it (mpc/process/compute_latency.hpp, SolveTimeModel): with a
// time model both NMPC solvers judge their deadline and report their solve time on the modelled clock, so the
// result is the same on every machine; the process side turns it into the plan's delay and waits on its clock
// for it.
#include <gtest/gtest.h>

#include <cstdio>
#include <utility>
#include <vector>

#include "config/loader/config_node.hpp"
#include "locomanip/mpc/closed_loop.hpp"
#include "locomanip/mpc/ipopt_solver.hpp"
#include "locomanip/mpc/riccati_solver.hpp"
#include "mpc/process/compute_latency.hpp"
#include "mpc_test_support.hpp"

namespace locomanip::mpc {
namespace {

ClosedLoopScenario Walk() {
  ClosedLoopScenario s;
  s.duration = 0.1;
  s.velocity = Vec3(0.5, 0.0, 0.0);
  s.seed = 3;
  return s;
}

// Solve every problem of a short walk with `solve(problem)`, collecting what it returns.
template <typename Solve>
auto SolveColdAlongAWalk(Solve solve) {
  NmpcConfig cfg;
  ClosedLoop loop(test::Robot(), cfg);
  std::vector<decltype(solve(loop.problem()))> out;
  EXPECT_TRUE(loop.Run(Walk(), [&](const ClosedLoopSample&) { out.push_back(solve(loop.problem())); }));
  EXPECT_GT(out.size(), 3u);
  return out;
}

// A deadline of 3.2 ms with d = 0.5 + 1.0 · iterations admits exactly 2 iterations (the third would end at
// 3.5 ms): a cold solve, which needs more without a deadline, stops after 2 and reports 2.5 ms, never late.
// (Two cold iterations may leave a constraint violation above the validity bound: then the exit is demoted to
// kConstraintViolation, as any time-capped iterate would be.)
template <typename Settings, typename Solver>
void ExpectModelledDeadline(Settings s, double margin_ms = 0.0, int expected_iterations = 2) {
  s.time_model = SolveTimeModel{true, 0.5, 1.0};
  s.time_cap_margin_ms = margin_ms;
  int capped = 0;
  for (const auto& [info, free_iterations] : SolveColdAlongAWalk([&](NmpcProblem& p) {
         Solution out(p.dims());
         Settings without = s;
         without.deadline_ms = 0.0;
         Solver unlimited(p, without);
         const int iterations = unlimited.Solve(nullptr, out).iterations;
         s.deadline_ms = 3.2;
         Solver solver(p, s);
         return std::make_pair(solver.Solve(nullptr, out), iterations);
       })) {
    ASSERT_GT(free_iterations, 2) << "the test needs solves that take longer than the deadline allows";
    EXPECT_EQ(info.iterations, expected_iterations);
    EXPECT_DOUBLE_EQ(info.solve_ms, 0.5 + 1.0 * expected_iterations);
    EXPECT_TRUE(info.status == SolveStatus::kTimeCapped || info.status == SolveStatus::kConstraintViolation)
        << ToString(info.status);
    capped += info.status == SolveStatus::kTimeCapped;
  }
  std::printf("%d of the modelled-deadline solves time-capped with a valid iterate\n", capped);
}

TEST(ComputeLatency, RiccatiSolverJudgesItsDeadlineOnTheModelledTime) {
  ExpectModelledDeadline<RiccatiSettings, RiccatiNmpcSolver>(NmpcConfig{}.riccati);
}

TEST(ComputeLatency, IpoptSolverJudgesItsDeadlineOnTheModelledTime) {
  ExpectModelledDeadline<IpoptSettings, IpoptNmpcSolver>(NmpcConfig{}.ipopt);
}

// The time cap stops time_cap_margin_ms before the deadline: with 1 ms of it the cap is 2.2 ms, so the second
// iteration (ending at 2.5 ms) is not started; both solvers alike.
TEST(ComputeLatency, TheTimeCapKeepsItsMarginBeforeTheDeadline) {
  ExpectModelledDeadline<RiccatiSettings, RiccatiNmpcSolver>(NmpcConfig{}.riccati, 1.0, 1);
  ExpectModelledDeadline<IpoptSettings, IpoptNmpcSolver>(NmpcConfig{}.ipopt, 1.0, 1);
}

TEST(ComputeLatency, WithoutAModelTheSolveTimeIsMeasured) {
  NmpcConfig cfg;
  for (const SolveInfo& info : SolveColdAlongAWalk([&](NmpcProblem& p) {
         RiccatiNmpcSolver solver(p, cfg.riccati);
         Solution out(p.dims());
         return solver.Solve(nullptr, out);
       })) {
    EXPECT_GT(info.solve_ms, 0.0);
    EXPECT_NE(info.solve_ms, 0.5 + 1.0 * info.iterations);
  }
}

config::ComputeSpec Spec(config::LatencyMode mode) {
  config::ComputeSpec c;
  c.mode = mode;
  c.cpu_scale = 2.0;
  c.decomposition_riccati = {0.25, 0.5};
  return c;
}

TEST(ComputeLatency, AppliesOnlyOnTheLockstepClockAndScalesTheModel) {
  const config::ComputeSpec spec = Spec(config::LatencyMode::kModelled);
  const ComputeLatency wall(spec, spec.decomposition_riccati, /*lockstep=*/false, 60.0);
  EXPECT_FALSE(wall.active());
  RiccatiSettings s;
  wall.Configure(s, -1.0);
  EXPECT_FALSE(s.time_model.enabled);
  EXPECT_EQ(s.deadline_ms, 0.0);

  const ComputeLatency lockstep(spec, spec.decomposition_riccati, /*lockstep=*/true, 60.0);
  ASSERT_TRUE(lockstep.active());
  lockstep.Configure(s, -1.0);
  EXPECT_TRUE(s.time_model.enabled);
  EXPECT_DOUBLE_EQ(s.time_model.Ms(3), 2.0 * (0.25 + 0.5 * 3));  // cpu_scale applied
  EXPECT_DOUBLE_EQ(s.deadline_ms, 1e3 / 60.0);                   // one period, as on the wall clock
  lockstep.Configure(s, 5.0);                                    // an explicit --deadline-ms wins
  EXPECT_DOUBLE_EQ(s.deadline_ms, 5.0);

  SolveInfo info;
  info.status = SolveStatus::kIterationCapped;
  info.iterations = 3;
  info.solve_ms = s.time_model.Ms(3);
  EXPECT_EQ(lockstep.DelayNs(info), 3'500'000);
  info.status = SolveStatus::kNotSolved;  // nothing solved: nothing to wait for
  EXPECT_EQ(lockstep.DelayNs(info), 0);
}

TEST(ComputeLatency, MeasuredModeRestatesTheWallTime) {
  const config::ComputeSpec spec = Spec(config::LatencyMode::kMeasured);
  const ComputeLatency latency(spec, spec.decomposition_riccati, true, 60.0);
  RiccatiSettings s;
  latency.Configure(s, -1.0);
  EXPECT_FALSE(s.time_model.enabled);  // the solver measures itself
  SolveInfo info;
  info.status = SolveStatus::kConverged;
  info.solve_ms = 1.25;
  EXPECT_EQ(latency.DelayNs(info), 2'500'000);
}

// A clock that records the waits instead of sleeping.
class RecordingClock final : public runtime::Clock {
 public:
  int64_t Now() const noexcept override { return now; }
  runtime::WaitStatus WaitUntil(int64_t t_ns) noexcept override {
    waits.push_back(t_ns);
    now = t_ns;
    return status;
  }
  bool simulated() const noexcept override { return true; }
  int64_t now = 0;
  runtime::WaitStatus status = runtime::WaitStatus::kOk;
  std::vector<int64_t> waits;
};

TEST(ComputeLatency, WaitsOnTheClockUntilThePlanIsVisible) {
  const config::ComputeSpec spec = Spec(config::LatencyMode::kModelled);
  const ComputeLatency latency(spec, spec.decomposition_riccati, true, 60.0);
  RecordingClock clock;
  clock.now = 1'000'000'000;
  SolveInfo info;
  info.status = SolveStatus::kConverged;
  info.solve_ms = 20.0;  // longer than the period: the loop then resumes on its grid after the wait
  EXPECT_TRUE(latency.WaitUntilVisible(clock, clock.now, info));
  ASSERT_EQ(clock.waits.size(), 1u);
  EXPECT_EQ(clock.waits[0], 1'020'000'000);
  clock.status = runtime::WaitStatus::kStopped;  // the run ended while waiting: the process stops
  EXPECT_FALSE(latency.WaitUntilVisible(clock, clock.now, info));
  const ComputeLatency none;
  EXPECT_TRUE(none.WaitUntilVisible(clock, clock.now, info));
  EXPECT_EQ(clock.waits.size(), 2u);  // inactive: no wait
}

TEST(ComputeLatency, WorldFilesNameTheirModels) {
  const config::WorldSpec ideal = config::ParseWorld("name: ideal\n", "ideal.yaml");
  EXPECT_TRUE(ideal.ideal());
  EXPECT_FALSE(ideal.compute.enabled());
  try {
    config::ParseWorld(
        "name: w\ncompute:\n  mode: modelled\n  decomposition_riccati: {constant_ms: 1, per_iteration_ms: "
        "1}\n",
        "w.yaml");
    FAIL() << "a modelled world without every model must be an error";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("decomposition_ipopt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("w.yaml"), std::string::npos) << e.what();
  }
  try {
    config::ParseWorld("name: w\ncompute:\n  mode: fast\n", "w.yaml");
    FAIL() << "an unknown mode must be an error";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("compute.mode"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace locomanip::mpc
