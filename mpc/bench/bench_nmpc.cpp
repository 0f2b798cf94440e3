// locomanip-bench-nmpc: a fixed, seeded closed-loop sequence of NMPC solves (default 10 s at 60 Hz = 600 solves,
// trotting at 0.5 m/s with the arm moving and +1 kg unknown payload at 5 s, warm-started as in the real loop) on
// the plant of mpc/plant.hpp. In every cycle BOTH solvers solve the same problem, each warm-started from its own
// shifted previous solution, at the same iteration cap (the loop itself is driven by --drive, default the
// configured solver): Ipopt (reference, ipopt_solver.hpp) and the Riccati interior-point solver
// (riccati_solver.hpp). Prints, per solver, the paper's Table I bins (12–13, 13–14, 14–15, 15–16, ≥ 16 ms),
// p50/p90/p99/max, iterations, time per iteration, the share of time in function evaluation, the constraint
// violation at exit, the number of invalid solves, and the ratio of the medians; then the Riccati solver alone
// for horizons N = 8, 16, 32 (runtime N: NmpcProblem and the recursion size everything from config.horizon).
// --json prints the same as JSON on stdout:
//   {"solvers": [{"name", "decision_variables", "constraints", "solves", "p50_ms", "p90_ms", "p99_ms", "max_ms",
//                 "iterations_p50", "iterations_mean", "ms_per_iteration_p50", "eval_share",
//                 "constraint_violation_p50", "constraint_violation_max", "invalid", "late", "max_iterations",
//                 "statuses": {…}, "bins_percent": {…}}, …],
//    "ratio_p50": ipopt p50 / riccati p50, "closed_loop_ok", "drive", "max_tilt_rad", "max_height_error_m", "seed",
//    "riccati_factorizations_mean", "riccati_simplified_steps_mean", "riccati_backtracks_mean",
//    "riccati_householder_stages", "riccati_simplified_newton_below", "riccati_probes_skipped_mean",
//    "riccati_phase_ms_mean" {setup, evaluation,
//    kkt_error, hessian, build_matrices, factorize, probe, corrector, line_search, finish},
//    "horizons": [{"N", "decision_variables", "solves", "p50_ms", "p99_ms", "max_ms", "iterations_mean",
//                  "invalid", "closed_loop_ok"}, …],
//    "recursion": {"repeats", "factorize_us_p50", "factorize_us_p99", "solve_us_p50", "solve_us_p99"}}
// The recursion alone: the Newton system of the mid-run solve (the Riccati solver's last one of that cycle),
// factorised and solved --recursion-repeats times in a row (default 2000; 0 = skip): the kernel's own cost,
// without the rest of the interior-point iteration and with warm caches.
//
// --trace FILE writes one CSV line per cycle (solve index, time, contact switches inside the horizon, each solver's
// time and iterations, the Riccati solver's factorisations, backtracks, last δ and μ, status): what found the
// once-per-gait-step spike (a contact switch entering the horizon, see mpc/README.md).
//
//   locomanip-bench-nmpc [--json] [--seed N] [--duration S] [--velocity V] [--max-iter N] [--config FILE]
//                        [--no-arm-motion] [--no-payload] [--drive ipopt|riccati] [--no-ipopt]
//                        [--horizons 8,16,32] [--horizon-duration S] [--trace FILE] [--simplified-newton E]
//                        [--recursion-repeats K]
// --simplified-newton E overrides riccati.simplified_newton_below of the config (0: off; riccati_solver.hpp).
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "locomanip/model/description.hpp"
#include "locomanip/mpc/closed_loop.hpp"

using namespace locomanip;
using namespace locomanip::mpc;

namespace {

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5));
  return v[i];
}

[[noreturn]] void Usage(const char* self) {
  std::fprintf(stderr,
               "usage: %s [--json] [--seed N] [--duration S] [--velocity V] [--max-iter N] [--config FILE]\n"
               "          [--no-arm-motion] [--no-payload] [--drive ipopt|riccati] [--no-ipopt]\n"
               "          [--horizons 8,16,32] [--horizon-duration S] [--trace FILE] [--simplified-newton E]\n"
               "          [--recursion-repeats K]\n",
               self);
  std::exit(2);
}

// Statistics of one solver over the sequence.
struct Series {
  std::string name;
  std::vector<double> ms, iters, per_iter, viol;
  double eval_sum = 0.0, solve_sum = 0.0;
  int invalid = 0, late = 0;
  std::map<std::string, int> statuses;

  void Add(const SolveInfo& in) {
    ms.push_back(in.solve_ms);
    iters.push_back(in.iterations);
    if (in.iterations > 0) per_iter.push_back(in.solve_ms / in.iterations);
    viol.push_back(in.constraint_violation);
    eval_sum += in.eval_ms;
    solve_sum += in.solve_ms;
    if (in.status == SolveStatus::kLate) ++late;
    else if (!in.valid) ++invalid;
    ++statuses[ToString(in.status)];
  }
  double n() const { return static_cast<double>(ms.size()); }
  double p(double q) const { return Percentile(ms, q); }
  double max() const { return ms.empty() ? 0.0 : *std::max_element(ms.begin(), ms.end()); }
  double it_mean() const {
    double s = 0.0;
    for (double v : iters) s += v;
    return ms.empty() ? 0.0 : s / n();
  }
  double share(double lo, double hi) const {
    return ms.empty() ? 0.0
                      : 100.0 * static_cast<double>(std::count_if(ms.begin(), ms.end(),
                                                                  [&](double v) { return v >= lo && v < hi; })) / n();
  }
  double viol_max() const { return viol.empty() ? 0.0 : *std::max_element(viol.begin(), viol.end()); }
};

void PrintJsonSeries(const Series& s, int dv, int nc, int max_iter) {
  std::printf("{\"name\": \"%s\", \"decision_variables\": %d, \"constraints\": %d, \"solves\": %d, \"p50_ms\": %.4f, "
              "\"p90_ms\": %.4f, \"p99_ms\": %.4f, \"max_ms\": %.4f, \"iterations_p50\": %.1f, "
              "\"iterations_mean\": %.2f, \"ms_per_iteration_p50\": %.4f, \"eval_share\": %.4f, "
              "\"constraint_violation_p50\": %.3e, \"constraint_violation_max\": %.3e, \"invalid\": %d, \"late\": %d, "
              "\"max_iterations\": %d, \"statuses\": {",
              s.name.c_str(), dv, nc, static_cast<int>(s.n()), s.p(0.5), s.p(0.9), s.p(0.99), s.max(),
              Percentile(s.iters, 0.5), s.it_mean(), Percentile(s.per_iter, 0.5),
              s.solve_sum > 0 ? s.eval_sum / s.solve_sum : 0.0, Percentile(s.viol, 0.5), s.viol_max(), s.invalid,
              s.late, max_iter);
  bool first = true;
  for (const auto& [k, v] : s.statuses) {
    std::printf("%s\"%s\": %d", first ? "" : ", ", k.c_str(), v);
    first = false;
  }
  std::printf("}, \"bins_percent\": {\"<12\": %.1f, \"12-13\": %.1f, \"13-14\": %.1f, \"14-15\": %.1f, "
              "\"15-16\": %.1f, \">=16\": %.1f}}",
              s.share(0, 12), s.share(12, 13), s.share(13, 14), s.share(14, 15), s.share(15, 16), s.share(16, 1e300));
}

void PrintTextSeries(const Series& s) {
  std::printf("\n  %s\n", s.name.c_str());
  std::printf("    Table I bins  %8s %8s %8s %8s %8s %8s\n", "<12", "12-13", "13-14", "14-15", "15-16", ">=16");
  std::printf("                  %7.1f%% %7.1f%% %7.1f%% %7.1f%% %7.1f%% %7.1f%%\n", s.share(0, 12), s.share(12, 13),
              s.share(13, 14), s.share(14, 15), s.share(15, 16), s.share(16, 1e300));
  std::printf("    solves %d   p50 %.3f ms   p90 %.3f ms   p99 %.3f ms   max %.3f ms\n", static_cast<int>(s.n()),
              s.p(0.5), s.p(0.9), s.p(0.99), s.max());
  std::printf("    iterations p50 %.0f, mean %.2f; time per iteration p50 %.3f ms; evaluation share %.1f%%\n",
              Percentile(s.iters, 0.5), s.it_mean(), Percentile(s.per_iter, 0.5),
              s.solve_sum > 0 ? 100.0 * s.eval_sum / s.solve_sum : 0.0);
  std::printf("    constraint violation at exit: p50 %.2e, max %.2e; invalid %d, late %d; statuses:",
              Percentile(s.viol, 0.5), s.viol_max(), s.invalid, s.late);
  for (const auto& [k, v] : s.statuses) std::printf(" %s=%d", k.c_str(), v);
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  bool json = false, arm_motion = true, payload = true, run_ipopt = true;
  uint32_t seed = 1;
  double duration = 10.0, velocity = 0.5, horizon_duration = 3.0;
  int max_iter = -1;
  double simplified_newton = -1.0;  // < 0: the config's
  int recursion_repeats = 2000;
  std::string config_path = DefaultNmpcConfigPath(), drive, horizons_arg = "8,16,32", trace_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) Usage(argv[0]);
      return argv[++i];
    };
    if (a == "--json") json = true;
    else if (a == "--seed") seed = static_cast<uint32_t>(std::strtoul(next(), nullptr, 10));
    else if (a == "--duration") duration = std::atof(next());
    else if (a == "--velocity") velocity = std::atof(next());
    else if (a == "--max-iter") max_iter = std::atoi(next());
    else if (a == "--config") config_path = next();
    else if (a == "--no-arm-motion") arm_motion = false;
    else if (a == "--no-payload") payload = false;
    else if (a == "--no-ipopt") run_ipopt = false;
    else if (a == "--drive") drive = next();
    else if (a == "--horizons") horizons_arg = next();
    else if (a == "--horizon-duration") horizon_duration = std::atof(next());
    else if (a == "--trace") trace_path = next();
    else if (a == "--simplified-newton") simplified_newton = std::atof(next());
    else if (a == "--recursion-repeats") recursion_repeats = std::atoi(next());
    else Usage(argv[0]);
  }
  if (!drive.empty() && drive != "ipopt" && drive != "riccati") Usage(argv[0]);
  std::vector<int> horizons;
  for (std::size_t pos = 0; pos < horizons_arg.size();) {
    const std::size_t end = std::min(horizons_arg.find(',', pos), horizons_arg.size());
    const int n = std::atoi(horizons_arg.substr(pos, end - pos).c_str());
    if (n > 0) horizons.push_back(n);
    pos = end + 1;
  }
  NmpcConfig cfg;
  NmpcRobot robot;
  try {
    cfg = LoadNmpcConfig(config_path);
    robot = MakeNmpcRobot(model::LoadRobotDescription(model::DefaultRobotDescriptionPath()));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "locomanip-bench-nmpc: %s\n", e.what());
    return 1;
  }
  if (max_iter > 0) {
    cfg.ipopt.max_iterations = max_iter;
    cfg.riccati.max_iterations = max_iter;
  }
  if (simplified_newton >= 0.0) cfg.riccati.simplified_newton_below = simplified_newton;
  if (!drive.empty()) cfg.solver = drive == "riccati" ? NmpcSolverType::kRiccati : NmpcSolverType::kIpopt;
  ClosedLoopScenario s;
  s.duration = duration;
  s.velocity = Vec3(velocity, 0.0, 0.0);
  s.arm_motion = arm_motion;
  s.payload_time = payload ? 0.5 * duration : -1.0;
  s.payload_mass = 1.0;
  s.position_noise = 1e-4;
  s.seed = seed;

  // ---- both solvers on the same sequence ----
  ClosedLoop loop(robot, cfg);
  NmpcProblem& problem = loop.problem();
  const Dims d = problem.dims();
  IpoptNmpcSolver ipopt(problem, cfg.ipopt);
  RiccatiNmpcSolver riccati(problem, cfg.riccati);
  Solution ic(d), iw(d), rc(d), rw(d);
  bool have_i = false, have_r = false;
  RiccatiRecursion snapshot(d.N);
  Series si, sr;
  si.name = "ipopt-3.11.9-mumps";
  sr.name = "riccati-ipm";
  const int total = static_cast<int>(duration * 60.0 + 0.5);
  double max_tilt = 0.0, max_height_error = 0.0;
  int n = 0;
  double factorizations = 0.0, simplified = 0.0, backtracks = 0.0, householder = 0.0, probes_skipped = 0.0;
  using Phase = RiccatiNmpcSolver::Stats::Phase;
  std::array<double, Phase::kNumPhases> phase_ms{};  // summed over the solves, then the mean
  constexpr std::array<const char*, Phase::kNumPhases> kPhaseNames = {
      "setup", "evaluation", "kkt_error", "hessian", "build_matrices", "factorize", "probe", "corrector",
      "line_search", "finish"};
  FILE* trace = trace_path.empty() ? nullptr : std::fopen(trace_path.c_str(), "w");
  if (trace != nullptr) {
    std::fprintf(trace, "solve,time_s,contact_changes,ipopt_ms,ipopt_iterations,riccati_ms,riccati_iterations,"
                        "factorizations,backtracks,regularization,mu,kkt_error,dual_infeasibility,primal_infeasibility,"
                        "complementarity,status,kkt_error_0,kkt_error_1,kkt_error_2,kkt_error_3,dual_2,primal_2,compl_2\n");
  }
  const bool ok = loop.Run(s, [&](const ClosedLoopSample& x) {
    if (run_ipopt) {
      const SolveInfo& a = ipopt.Solve(have_i ? &iw : nullptr, ic);
      si.Add(a);
      if (a.valid) {
        ShiftSolution(ic, iw);
        have_i = true;
      }
    }
    const SolveInfo& b = riccati.Solve(have_r ? &rw : nullptr, rc);
    sr.Add(b);
    factorizations += riccati.last_stats().riccati_factorizations;
    simplified += riccati.last_stats().simplified_newton_steps;
    probes_skipped += riccati.last_stats().probes_skipped;
    backtracks += riccati.last_stats().line_search_backtracks;
    householder += riccati.last_stats().householder_stages;
    for (int i = 0; i < Phase::kNumPhases; ++i) phase_ms[i] += riccati.last_stats().phase_ms[i];
    if (trace != nullptr) {
      // Contact switches inside the horizon (k → k + 1) and against the previous cycle's shifted schedule.
      int changes = 0;
      for (int k = 0; k + 1 < d.N; ++k)
        for (int l = 0; l < kNumFeet; ++l) changes += problem.stage(k).contact[l] != problem.stage(k + 1).contact[l];
      const RiccatiNmpcSolver::Stats& st = riccati.last_stats();
      std::fprintf(trace, "%d,%.4f,%d,%.4f,%d,%.4f,%d,%d,%d,%.3e,%.3e,%.3e,%.3e,%.3e,%.3e,%s", n, x.time,
                   changes, run_ipopt ? si.ms.back() : 0.0, run_ipopt ? static_cast<int>(si.iters.back()) : 0,
                   b.solve_ms, b.iterations, st.riccati_factorizations, st.line_search_backtracks, st.regularization,
                   st.mu, st.kkt_error, st.dual_infeasibility, st.primal_infeasibility, st.complementarity,
                   ToString(b.status));
      // E at the first iterates (blank past the last), and the parts of E at iterate 2.
      for (int i = 0; i < 4; ++i) {
        if (i < st.history_size)
          std::fprintf(trace, ",%.3e", st.history[i].kkt_error);
        else
          std::fprintf(trace, ",");
      }
      if (st.history_size > 2)
        std::fprintf(trace, ",%.3e,%.3e,%.3e", st.history[2].dual_infeasibility, st.history[2].primal_infeasibility,
                     st.history[2].complementarity);
      else
        std::fprintf(trace, ",,,");
      std::fprintf(trace, "\n");
    }
    if (b.valid) {
      ShiftSolution(rc, rw);
      have_r = true;
    }
    if (n == total / 2) snapshot = riccati.recursion();
    max_tilt = std::max({max_tilt, std::abs(x.x(xi::kTheta)), std::abs(x.x(xi::kTheta + 1))});
    max_height_error = std::max(max_height_error, std::abs(x.height_error));
    ++n;
    if (n % 10 == 0 || n == total) {
      std::fprintf(stderr, "\r[%4d/%4d] ipopt %6.2f ms, riccati %6.3f ms   ", n, total,
                   si.ms.empty() ? 0.0 : si.ms.back(), sr.ms.back());
      std::fflush(stderr);
    }
  });
  std::fprintf(stderr, "\n");
  if (trace != nullptr) std::fclose(trace);
  factorizations /= std::max(1, n);
  simplified /= std::max(1, n);
  probes_skipped /= std::max(1, n);
  backtracks /= std::max(1, n);
  double phase_total = 0.0;
  for (double& v : phase_ms) {
    v /= std::max(1, n);
    phase_total += v;
  }
  const double ratio = run_ipopt && sr.p(0.5) > 0 ? si.p(0.5) / sr.p(0.5) : 0.0;

  // ---- the recursion alone, on the mid-run Newton system ----
  std::vector<double> factorize_us, solve_us;
  for (int i = 0; i < recursion_repeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const RiccatiRecursion::Result r = snapshot.Factorize(/*first_state_fixed=*/true);
    const auto t1 = std::chrono::steady_clock::now();
    snapshot.Solve(StateVector::Zero());
    const auto t2 = std::chrono::steady_clock::now();
    if (r != RiccatiRecursion::Result::kOk) break;  // cannot happen: the solver factorised this system
    factorize_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    solve_us.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count());
  }

  // ---- the Riccati solver alone at several horizons ----
  struct HorizonResult {
    int N = 0, dv = 0;
    Series s;
    bool ok = false;
  };
  std::vector<HorizonResult> hr;
  for (int N : horizons) {
    NmpcConfig c = cfg;
    c.horizon = N;
    c.solver = NmpcSolverType::kRiccati;
    ClosedLoop l(robot, c);
    ClosedLoopScenario hs = s;
    hs.duration = horizon_duration;
    hs.payload_time = payload ? 0.5 * horizon_duration : -1.0;
    HorizonResult r;
    r.N = N;
    r.dv = l.problem().dims().num_variables();
    r.s.name = "riccati-ipm N=" + std::to_string(N);
    r.ok = l.Run(hs, [&](const ClosedLoopSample& x) { r.s.Add(x.info); });
    std::fprintf(stderr, "N = %d: %d solves\n", N, static_cast<int>(r.s.n()));
    hr.push_back(std::move(r));
  }

  const int dv = d.num_variables(), nc = d.num_constraints();
  if (json) {
    std::printf("{\"solvers\": [");
    if (run_ipopt) {
      PrintJsonSeries(si, dv, nc, cfg.ipopt.max_iterations);
      std::printf(", ");
    }
    PrintJsonSeries(sr, dv, nc, cfg.riccati.max_iterations);
    std::printf("], \"ratio_p50\": %.2f, \"closed_loop_ok\": %s, \"drive\": \"%s\", \"max_tilt_rad\": %.4f, "
                "\"max_height_error_m\": %.4f, \"seed\": %u, \"riccati_factorizations_mean\": %.2f, "
                "\"riccati_simplified_steps_mean\": %.2f, \"riccati_backtracks_mean\": %.2f, "
                "\"riccati_householder_stages\": %.0f, \"riccati_simplified_newton_below\": %g, "
                "\"riccati_probes_skipped_mean\": %.2f, ",
                ratio, ok ? "true" : "false", ToString(cfg.solver), max_tilt, max_height_error, seed,
                factorizations, simplified, backtracks, householder, cfg.riccati.simplified_newton_below,
                probes_skipped);
    std::printf("\"riccati_phase_ms_mean\": {");
    for (int i = 0; i < Phase::kNumPhases; ++i)
      std::printf("%s\"%s\": %.4f", i > 0 ? ", " : "", kPhaseNames[i], phase_ms[i]);
    std::printf("}, \"horizons\": [");
    for (std::size_t i = 0; i < hr.size(); ++i) {
      const HorizonResult& r = hr[i];
      std::printf("%s{\"N\": %d, \"decision_variables\": %d, \"solves\": %d, \"p50_ms\": %.4f, \"p99_ms\": %.4f, "
                  "\"max_ms\": %.4f, \"iterations_mean\": %.2f, \"invalid\": %d, \"closed_loop_ok\": %s}",
                  i ? ", " : "", r.N, r.dv, static_cast<int>(r.s.n()), r.s.p(0.5), r.s.p(0.99), r.s.max(),
                  r.s.it_mean(), r.s.invalid + r.s.late, r.ok ? "true" : "false");
    }
    std::printf("], \"recursion\": {\"repeats\": %d, \"factorize_us_p50\": %.3f, \"factorize_us_p99\": %.3f, "
                "\"solve_us_p50\": %.3f, \"solve_us_p99\": %.3f}}\n",
                static_cast<int>(factorize_us.size()), Percentile(factorize_us, 0.5), Percentile(factorize_us, 0.99),
                Percentile(solve_us, 0.5), Percentile(solve_us, 0.99));
    return ok ? 0 : 1;
  }
  std::printf("NMPC benchmark: %d decision variables, %d constraint rows, N = %d, max_iter = %d (both), seed %u\n",
              dv, nc, d.N, cfg.riccati.max_iterations, seed);
  std::printf("scenario: %.1f s closed loop driven by %s, trot at %.2f m/s, arm %s, payload %s; malloc tuned: %s\n",
              duration, ToString(cfg.solver), velocity, arm_motion ? "moving" : "fixed",
              payload ? "+1 kg at half time" : "none", ipopt.malloc_tuned() ? "yes" : "no");
  std::printf("every cycle both solvers solve the same problem, each warm-started from its own shifted solution\n");
  if (run_ipopt) PrintTextSeries(si);
  PrintTextSeries(sr);
  // One factorisation per exact iteration; beyond that, inertia corrections (re-factorisations with δ > 0).
  const double inertia_corrections = factorizations - (sr.it_mean() - simplified);
  std::printf("    Riccati factorisations per solve %.2f (inertia corrections %.2f), simplified "
              "Newton steps per solve %.2f (simplified_newton_below %g), line-search backtracks per solve %.2f, "
              "stages on the Householder basis (D_λ ill conditioned) %.0f in total, Mehrotra probes skipped "
              "(μ at its floor) per solve %.2f\n",
              factorizations, std::max(0.0, inertia_corrections), simplified, cfg.riccati.simplified_newton_below,
              backtracks, householder, probes_skipped);
  std::printf("    Riccati time by phase, mean per solve:");
  for (int i = 0; i < Phase::kNumPhases; ++i)
    std::printf("%s %s %.3f ms (%.0f %%)", i > 0 ? "," : "", kPhaseNames[i], phase_ms[i],
                phase_total > 0.0 ? 100.0 * phase_ms[i] / phase_total : 0.0);
  std::printf("\n");
  if (run_ipopt) std::printf("\n  ratio of medians ipopt / riccati: %.1f\n", ratio);
  std::printf("  closed loop: %s, max |roll|,|pitch| %.4f rad, max |height error| %.4f m\n", ok ? "ok" : "FAILED",
              max_tilt, max_height_error);
  if (!factorize_us.empty()) {
    std::printf("\n  Riccati recursion alone, the Newton system of solve %d repeated %d times (N = %d): Factorize "
                "p50 %.1f us, p99 %.1f us; Solve p50 %.1f us, p99 %.1f us\n",
                total / 2, static_cast<int>(factorize_us.size()), d.N, Percentile(factorize_us, 0.5),
                Percentile(factorize_us, 0.99), Percentile(solve_us, 0.5), Percentile(solve_us, 0.99));
  }
  if (!hr.empty()) {
    std::printf("\n  Riccati solver alone, %.1f s closed loop per horizon\n", horizon_duration);
    std::printf("  %4s %6s %7s %9s %9s %9s %8s %8s\n", "N", "vars", "solves", "p50 ms", "p99 ms", "max ms", "it mean",
                "invalid");
    for (const HorizonResult& r : hr) {
      std::printf("  %4d %6d %7d %9.3f %9.3f %9.3f %8.2f %8d%s\n", r.N, r.dv, static_cast<int>(r.s.n()), r.s.p(0.5),
                  r.s.p(0.99), r.s.max(), r.s.it_mean(), r.s.invalid + r.s.late, r.ok ? "" : "  (closed loop FAILED)");
    }
  }
  return ok ? 0 : 1;
}
