// Claims (issue #5), on a seeded closed-loop sequence (trot at 0.5 m/s, arm moving, +1 kg unknown payload, position
// noise; the plant of plant.hpp) of ≥ 100 NMPC problems:
//  (b) run to a tight tolerance, the Riccati interior-point solver and Ipopt reach the same primal solution
//      (relative difference ≤ 1e-6) and the same active set of friction rows and bounds;
//  (c) under the same 10-iteration cap, each warm-started from its own shifted previous solution, the Riccati
//      solver's final KKT residual and constraint violation (measured by NmpcKktEvaluator, independent of both
//      solvers) are no worse than Ipopt's on ≥ 95 % of the problems;
//  the Riccati solver converges from the cold start, and its Solve does not allocate (warm and cold).
// Behaviour only: nothing here depends on timing.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "alloc_guard.hpp"
#include "config/loader/config_node.hpp"
#include "locomanip/mpc/closed_loop.hpp"
#include "locomanip/mpc/kkt.hpp"
#include "locomanip/mpc/riccati_solver.hpp"
#include "mpc_test_support.hpp"

namespace locomanip::mpc {
namespace {

ClosedLoopScenario Scenario(double duration) {
  ClosedLoopScenario s;
  s.duration = duration;
  s.velocity = Vec3(0.5, 0.0, 0.0);
  s.arm_motion = true;
  s.payload_time = 0.5 * duration;
  s.payload_mass = 1.0;
  s.position_noise = 1e-4;
  s.seed = 7;
  return s;
}

// Inequalities at a primal-dual point: +1 active, 0 inactive, −1 ambiguous (degenerate: multiplier and slack both
// tiny). Friction rows of stance feet, then the finite variable bounds that are not fixed.
std::vector<int> ActiveSet(NmpcProblem& p, const Solution& s) {
  const int nv = p.dims().num_variables(), nc = p.dims().num_constraints();
  std::vector<double> lo(nv), up(nv), rlo(nc), rup(nc), c(nc);
  p.VariableBounds(lo.data(), up.data());
  p.ConstraintBounds(rlo.data(), rup.data());
  p.EvalConstraints(s.z.data(), c.data());
  std::vector<int> out;
  auto classify = [&](double slack, double mult) {
    if (slack < 1e-6 && mult > 1e-7) return 1;
    if (slack > 1e-4 && mult < 1e-8) return 0;
    return -1;
  };
  for (int i = 0; i < nc; ++i)
    if (rup[i] < 1e19 && rlo[i] < -1e19) out.push_back(classify(rup[i] - c[i], s.lambda(i)));
  for (int i = 0; i < nv; ++i) {
    if (lo[i] == up[i]) continue;
    if (lo[i] > -1e19) out.push_back(classify(s.z(i) - lo[i], s.z_L(i)));
    if (up[i] < 1e19) out.push_back(classify(up[i] - s.z(i), s.z_U(i)));
  }
  return out;
}

// The default Riccati solver along the closed loop of Scenario(duration), warm-started from its own shifted
// solutions; check(info, stats) after every solve. Returns the number of solves.
template <typename Check>
int ForEachWarmStartedSolve(double duration, Check check) {
  NmpcConfig cfg;
  cfg.solver = NmpcSolverType::kRiccati;
  ClosedLoop loop(test::Robot(), cfg);
  RiccatiNmpcSolver solver(loop.problem(), cfg.riccati);
  Solution a(loop.problem().dims()), b(loop.problem().dims());
  bool have = false;
  int n = 0;
  EXPECT_TRUE(loop.Run(Scenario(duration), [&](const ClosedLoopSample&) {
    const SolveInfo& info = solver.Solve(have ? &b : nullptr, a);
    check(info, solver.last_stats());
    ShiftSolution(a, b);
    have = true;
    ++n;
  }));
  return n;
}

TEST(RiccatiNmpcSolver, MatchesIpoptOnAClosedLoopSequence) {
  NmpcConfig cfg;  // shipped defaults: N = 8, paper's weights, 10 iterations
  cfg.solver = NmpcSolverType::kRiccati;  // the sequence is driven by the Riccati solver
  ClosedLoop loop(test::Robot(), cfg);
  NmpcProblem& p = loop.problem();
  const Dims d = p.dims();
  IpoptNmpcSolver ipopt_cap(p, cfg.ipopt);
  RiccatiNmpcSolver riccati_cap(p, cfg.riccati);
  IpoptSettings tight_ip = cfg.ipopt;
  tight_ip.tolerance = 1e-10;
  tight_ip.constraint_tolerance = 1e-10;
  tight_ip.max_iterations = 300;
  IpoptNmpcSolver ipopt_tight(p, tight_ip);
  RiccatiSettings tight_r = cfg.riccati;
  tight_r.tolerance = 1e-10;
  tight_r.constraint_tolerance = 1e-10;
  tight_r.max_iterations = 300;
  RiccatiNmpcSolver riccati_tight(p, tight_r);
  NmpcKktEvaluator kkt(p);

  Solution ic(d), iw(d), rc(d), rw(d), it(d), rt(d);
  bool have_i = false, have_r = false;
  int problems = 0, same_primal = 0, same_active = 0, both_converged = 0, not_worse = 0, ambiguous = 0;
  int riccati_cap_valid = 0, ipopt_cap_valid = 0, riccati_cap_converged = 0, ipopt_cap_converged = 0;
  double worst_rel = 0.0;
  const bool ok = loop.Run(Scenario(2.0), [&](const ClosedLoopSample& x) {
    ++problems;
    EXPECT_TRUE(x.info.valid) << "closed-loop Riccati solve at t = " << x.time << ": " << ToString(x.info.status);
    // (c) the 10-iteration cap, each warm-started from its own shifted previous solution.
    const SolveInfo ii = ipopt_cap.Solve(have_i ? &iw : nullptr, ic);
    const SolveInfo ri = riccati_cap.Solve(have_r ? &rw : nullptr, rc);
    ipopt_cap_valid += ii.valid;
    riccati_cap_valid += ri.valid;
    ipopt_cap_converged += ii.status == SolveStatus::kConverged;
    riccati_cap_converged += ri.status == SolveStatus::kConverged;
    const KktResidual ki = kkt.Evaluate(ic), kr = kkt.Evaluate(rc);
    // "No worse": within rounding of the other's value, or both below 1e-9.
    const bool nw = kr.kkt <= std::max(ki.kkt * (1.0 + 1e-6), 1e-9) &&
                    kr.constraint_violation <= std::max(ki.constraint_violation * (1.0 + 1e-6), 1e-9);
    not_worse += nw;
    if (!nw || problems <= 3) {
      std::printf("t %.3f cap: ipopt %s it %d kkt %.2e viol %.2e | riccati %s it %d kkt %.2e viol %.2e\n", x.time,
                  ToString(ii.status), ii.iterations, ki.kkt, ki.constraint_violation, ToString(ri.status),
                  ri.iterations, kr.kkt, kr.constraint_violation);
    }
    if (ii.valid) { ShiftSolution(ic, iw); have_i = true; }
    if (ri.valid) { ShiftSolution(rc, rw); have_r = true; }
    // (b) tight tolerance; every 10th problem from the cold start (both solvers).
    const bool cold = problems % 10 == 1;
    const SolveInfo ti = ipopt_tight.Solve(cold ? nullptr : &iw, it);
    const SolveInfo tr = riccati_tight.Solve(cold ? nullptr : &rw, rt);
    if (ti.status != SolveStatus::kConverged || tr.status != SolveStatus::kConverged) {
      std::printf("t %.3f tight: ipopt %s (%d it), riccati %s (%d it, kkt %.2e)\n", x.time, ToString(ti.status),
                  ti.iterations, ToString(tr.status), tr.iterations, riccati_tight.last_stats().kkt_error);
      return;
    }
    ++both_converged;
    const double rel = (rt.z - it.z).norm() / it.z.norm();
    worst_rel = std::max(worst_rel, rel);
    same_primal += rel <= 1e-6;
    const std::vector<int> ai = ActiveSet(p, it), ar = ActiveSet(p, rt);
    bool same = ai.size() == ar.size();
    for (std::size_t j = 0; same && j < ai.size(); ++j) {
      if (ai[j] < 0 || ar[j] < 0) { ++ambiguous; continue; }
      same = ai[j] == ar[j];
    }
    same_active += same;
    if (rel > 1e-6 || !same) std::printf("t %.3f tight: rel %.2e, same active set %d\n", x.time, rel, same);
  });
  EXPECT_TRUE(ok);
  std::printf("%d problems; tight: both converged %d, same primal %d (worst rel %.2e), same active set %d "
              "(ambiguous entries %d); cap: not worse %d; valid ipopt %d riccati %d; converged ipopt %d riccati %d\n",
              problems, both_converged, same_primal, worst_rel, same_active, ambiguous, not_worse, ipopt_cap_valid,
              riccati_cap_valid, ipopt_cap_converged, riccati_cap_converged);
  EXPECT_GE(problems, 100);
  EXPECT_EQ(both_converged, problems);
  EXPECT_EQ(same_primal, both_converged);
  EXPECT_EQ(same_active, both_converged);
  EXPECT_GE(not_worse, static_cast<int>(std::ceil(0.95 * problems)));
  EXPECT_EQ(riccati_cap_valid, problems);
}

TEST(RiccatiNmpcSolver, SolveDoesNotAllocate) {
  NmpcConfig cfg;
  cfg.solver = NmpcSolverType::kRiccati;
  ClosedLoop loop(test::Robot(), cfg);
  NmpcProblem& p = loop.problem();
  RiccatiNmpcSolver solver(p, cfg.riccati);
  Solution a(p.dims()), b(p.dims());
  int n = 0;
  std::size_t allocations = 0;
  ASSERT_TRUE(loop.Run(Scenario(0.3), [&](const ClosedLoopSample&) {
    if (n++ == 0) {
      solver.Solve(nullptr, a);  // warm-up
      return;
    }
    ShiftSolution(a, b);
    locomanip::test::AllocationGuard guard;
    solver.Solve(nullptr, a);  // cold
    solver.Solve(&b, a);       // warm
    allocations += guard.allocations();
  }));
  EXPECT_GT(n, 10);
  EXPECT_EQ(allocations, 0u);
}

// The time-by-phase breakdown accounts for the solve: the phases are the consecutive intervals between marks
// from the start of Solve to just before solve_ms is taken, so they are non-negative, sum to at most solve_ms,
// and a solve that factorised spent time in Factorize and BuildMatrices.
TEST(RiccatiNmpcSolver, PhaseTimesPartitionTheSolveTime) {
  const int n = ForEachWarmStartedSolve(0.3, [](const SolveInfo& info, const RiccatiNmpcSolver::Stats& st) {
    double sum = 0.0;
    for (double v : st.phase_ms) {
      EXPECT_GE(v, 0.0);
      sum += v;
    }
    EXPECT_LE(sum, info.solve_ms + 1e-9);
    EXPECT_GT(sum, 0.0);
    if (st.riccati_factorizations > 0) {
      EXPECT_GT(st.phase_ms[RiccatiNmpcSolver::Stats::kFactorize], 0.0);
      EXPECT_GT(st.phase_ms[RiccatiNmpcSolver::Stats::kBuildMatrices], 0.0);
    }
  });
  EXPECT_GT(n, 10);
}

// Stats::history holds E at every iterate (the initial point first, the returned one last), and the Mehrotra
// probe is skipped only after the first iteration (μ must have reached its floor with a full step first);
// on a warm-started walking sequence it is skipped in some iteration.
TEST(RiccatiNmpcSolver, RecordsEveryIterateAndSkipsTheProbeOnlyAtTheBarrierFloor) {
  int skipped = 0;
  const int n = ForEachWarmStartedSolve(0.3, [&](const SolveInfo& info, const RiccatiNmpcSolver::Stats& st) {
    ASSERT_TRUE(info.valid) << ToString(info.status);
    ASSERT_EQ(st.history_size, std::min(info.iterations + 1, RiccatiNmpcSolver::Stats::kHistory));
    EXPECT_EQ(st.history[st.history_size - 1].kkt_error, st.kkt_error);
    EXPECT_GE(st.probes_skipped, 0);
    EXPECT_LE(st.probes_skipped, std::max(0, info.iterations - 1));
    skipped += st.probes_skipped;
  });
  EXPECT_GT(n, 10);
  EXPECT_GT(skipped, 0);
}

// Simplified Newton steps (riccati.simplified_newton_below): the same converged solutions as exact Newton steps
// on every problem of the sequence, with fewer factorisations, and still no allocation.
TEST(RiccatiNmpcSolver, SimplifiedNewtonStepsReachTheSameSolutionsWithFewerFactorisations) {
  NmpcConfig cfg;
  cfg.solver = NmpcSolverType::kRiccati;
  ClosedLoop loop(test::Robot(), cfg);
  NmpcProblem& p = loop.problem();
  RiccatiSettings with = cfg.riccati;
  with.simplified_newton_below = 1e-4;
  RiccatiSettings without = cfg.riccati;
  without.simplified_newton_below = 0.0;
  RiccatiNmpcSolver exact(p, without), simplified(p, with);
  const Dims d = p.dims();
  Solution ea(d), ew(d), sa(d), sw(d);
  bool have_e = false, have_s = false;
  int problems = 0, both_converged = 0, same = 0, steps = 0, fact_exact = 0, fact_simplified = 0;
  std::size_t allocations = 0;
  double worst_rel = 0.0;
  ASSERT_TRUE(loop.Run(Scenario(2.0), [&](const ClosedLoopSample&) {
    ++problems;
    const SolveInfo ie = exact.Solve(have_e ? &ew : nullptr, ea);
    SolveInfo is;
    {
      locomanip::test::AllocationGuard guard;
      is = simplified.Solve(have_s ? &sw : nullptr, sa);
      allocations += guard.allocations();
    }
    fact_exact += exact.last_stats().riccati_factorizations;
    fact_simplified += simplified.last_stats().riccati_factorizations;
    steps += simplified.last_stats().simplified_newton_steps;
    if (ie.status == SolveStatus::kConverged && is.status == SolveStatus::kConverged) {
      ++both_converged;
      const double rel = (sa.z - ea.z).norm() / ea.z.norm();
      worst_rel = std::max(worst_rel, rel);
      same += rel <= 1e-6;
    }
    if (ie.valid) { ShiftSolution(ea, ew); have_e = true; }
    if (is.valid) { ShiftSolution(sa, sw); have_s = true; }
  }));
  std::printf("%d problems: both converged %d, same solution %d (worst rel %.2e); factorisations %d exact, %d "
              "with %d simplified steps\n", problems, both_converged, same, worst_rel, fact_exact, fact_simplified, steps);
  EXPECT_GE(problems, 100);
  EXPECT_EQ(both_converged, problems);
  EXPECT_EQ(same, problems);
  EXPECT_GT(steps, problems / 2) << "the simplified step should be taken on most warm-started solves";
  EXPECT_LT(fact_simplified, fact_exact);
  EXPECT_EQ(allocations, 0u);
}

// A warm start whose equality multipliers are far off (scaled by a seeded random ±1000) makes the Lagrangian
// Hessian indefinite on the constraints' null space: the solver must regularise (re-factorise with δ > 0,
// each retry adding the δ difference to the matrices it already built) and still reach the solution the
// unperturbed warm start reaches.
TEST(RiccatiNmpcSolver, InertiaCorrectionHandlesAnIndefiniteStartAndReachesTheSameSolution) {
  NmpcConfig cfg;
  cfg.solver = NmpcSolverType::kRiccati;
  ClosedLoop loop(test::Robot(), cfg);
  NmpcProblem& p = loop.problem();
  RiccatiNmpcSolver solver(p, cfg.riccati);
  RiccatiSettings tight = cfg.riccati;  // the comparison at the tolerance of MatchesIpoptOnAClosedLoopSequence
  tight.tolerance = 1e-10;
  tight.constraint_tolerance = 1e-10;
  tight.max_iterations = 300;
  RiccatiNmpcSolver tight_solver(p, tight);
  const Dims d = p.dims();
  Solution a(d), b(d), reference(d), bad(d);
  bool have = false;
  int n = 0, corrected = 0;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> U(-1000.0, 1000.0);
  ASSERT_TRUE(loop.Run(Scenario(0.3), [&](const ClosedLoopSample&) {
    if (have && n % 3 == 0) {
      bad = b;
      for (int k = 0; k < d.N; ++k)
        for (int r = 0; r < kNumDynamicsRows + kNumHolonomicRows; ++r) bad.lambda(d.row_offset(k) + r) *= U(rng);
      const SolveInfo& info_bad = tight_solver.Solve(&bad, reference);
      const RiccatiNmpcSolver::Stats stats_bad = tight_solver.last_stats();
      const Eigen::VectorXd z_bad = reference.z;
      ASSERT_EQ(info_bad.status, SolveStatus::kConverged) << "cycle " << n;
      const SolveInfo& info = tight_solver.Solve(&b, reference);
      ASSERT_EQ(info.status, SolveStatus::kConverged) << "cycle " << n;
      EXPECT_LE((z_bad - reference.z).norm() / reference.z.norm(), 1e-6) << "cycle " << n;
      if (stats_bad.riccati_factorizations > info_bad.iterations) ++corrected;
    }
    const SolveInfo& info = solver.Solve(have ? &b : nullptr, a);
    ASSERT_TRUE(info.valid);
    ShiftSolution(a, b);
    have = true;
    ++n;
  }));
  EXPECT_GT(corrected, 0);
}

TEST(RiccatiNmpcSolver, ConvergesFromTheColdStartOnEveryProblemOfAShortSequence) {
  NmpcConfig cfg;
  cfg.solver = NmpcSolverType::kRiccati;
  ClosedLoop loop(test::Robot(), cfg);
  RiccatiSettings st = cfg.riccati;
  st.max_iterations = 50;
  RiccatiNmpcSolver cold(loop.problem(), st);
  Solution out(loop.problem().dims());
  int n = 0, converged = 0, worst = 0;
  ASSERT_TRUE(loop.Run(Scenario(0.5), [&](const ClosedLoopSample&) {
    const SolveInfo& info = cold.Solve(nullptr, out);
    ++n;
    converged += info.status == SolveStatus::kConverged;
    worst = std::max(worst, info.iterations);
  }));
  std::printf("%d cold solves, %d converged, at most %d iterations\n", n, converged, worst);
  EXPECT_EQ(converged, n);
}

TEST(RiccatiNmpcSolver, SolverIsSelectableInTheConfigWithCheckedValues) {
  const NmpcConfig file = LoadNmpcConfig(DefaultNmpcConfigPath());
  const NmpcConfig def;
  EXPECT_EQ(file.solver, def.solver);
  EXPECT_EQ(file.riccati.max_iterations, def.riccati.max_iterations);
  EXPECT_EQ(file.riccati.tolerance, def.riccati.tolerance);
  EXPECT_EQ(file.riccati.constraint_tolerance, def.riccati.constraint_tolerance);
  EXPECT_EQ(ParseNmpcConfig("solver: riccati\n", "s.yaml").solver, NmpcSolverType::kRiccati);
  EXPECT_EQ(ParseNmpcConfig("solver: ipopt\n", "s.yaml").solver, NmpcSolverType::kIpopt);
  EXPECT_EQ(file.riccati.simplified_newton_below, def.riccati.simplified_newton_below);
  EXPECT_EQ(ParseNmpcConfig("riccati:\n  simplified_newton_below: 1.0e-4\n", "s.yaml").riccati.simplified_newton_below,
            1e-4);
  try {
    ParseNmpcConfig("riccati:\n  simplified_newton_below: -1\n", "neg.yaml");
    FAIL() << "negative simplified_newton_below accepted";
  } catch (const config::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("neg.yaml:2"), std::string::npos) << what;
    EXPECT_NE(what.find("riccati.simplified_newton_below"), std::string::npos) << what;
  }
  try {
    ParseNmpcConfig("horizon: 8\nsolver: hpipm\n", "bad.yaml");
    FAIL() << "unknown solver accepted";
  } catch (const config::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.yaml:2"), std::string::npos) << what;
    EXPECT_NE(what.find("solver"), std::string::npos) << what;
    EXPECT_NE(what.find("hpipm"), std::string::npos) << what;
  }
  EXPECT_THROW(ParseNmpcConfig("riccati: {tolerance: -1}\n", "neg.yaml"), config::ConfigError);
  EXPECT_THROW(ParseNmpcConfig("riccati: {tolerence: 1e-6}\n", "typo.yaml"), config::ConfigError);
}

}  // namespace
}  // namespace locomanip::mpc
