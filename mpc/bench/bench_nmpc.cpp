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
#include "record/json.hpp"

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

// One solver's series as JSON (record/json.hpp, the project's one JSON library).
record::Json SeriesJson(const Series& s, int dv, int nc, int max_iter) {
  using record::JsonNumber;
  record::Json statuses = record::Json::object();
  for (const auto& [k, v] : s.statuses) statuses[k] = v;
  return {{"name", s.name},
          {"decision_variables", dv},
          {"constraints", nc},
          {"solves", static_cast<int>(s.n())},
          {"p50_ms", JsonNumber(s.p(0.5))},
          {"p90_ms", JsonNumber(s.p(0.9))},
          {"p99_ms", JsonNumber(s.p(0.99))},
          {"max_ms", JsonNumber(s.max())},
          {"iterations_p50", JsonNumber(Percentile(s.iters, 0.5))},
          {"iterations_mean", JsonNumber(s.it_mean())},
          {"ms_per_iteration_p50", JsonNumber(Percentile(s.per_iter, 0.5))},
          {"eval_share", JsonNumber(s.solve_sum > 0 ? s.eval_sum / s.solve_sum : 0.0)},
          {"constraint_violation_p50", JsonNumber(Percentile(s.viol, 0.5))},
          {"constraint_violation_max", JsonNumber(s.viol_max())},
          {"invalid", s.invalid},
          {"late", s.late},
          {"max_iterations", max_iter},
          {"statuses", statuses},
          {"bins_percent",
           {{"<12", JsonNumber(s.share(0, 12))},
            {"12-13", JsonNumber(s.share(12, 13))},
            {"13-14", JsonNumber(s.share(13, 14))},
            {"14-15", JsonNumber(s.share(14, 15))},
            {"15-16", JsonNumber(s.share(15, 16))},
            {">=16", JsonNumber(s.share(16, 1e300))}}}};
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

// The command line.
struct Options {
  bool json = false, arm_motion = true, payload = true, run_ipopt = true;
  uint32_t seed = 1;
  double duration = 10.0, velocity = 0.5, horizon_duration = 3.0;
  int max_iter = -1;
  double simplified_newton = -1.0;  // < 0: the config's
  int recursion_repeats = 2000;
  std::string config_path = DefaultNmpcConfigPath(), drive, trace_path;
  std::vector<int> horizons;
};

Options ParseOptions(int argc, char** argv) {
  Options o;
  std::string horizons_arg = "8,16,32";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) Usage(argv[0]);
      return argv[++i];
    };
    if (a == "--json")
      o.json = true;
    else if (a == "--seed")
      o.seed = static_cast<uint32_t>(std::strtoul(next(), nullptr, 10));
    else if (a == "--duration")
      o.duration = std::atof(next());
    else if (a == "--velocity")
      o.velocity = std::atof(next());
    else if (a == "--max-iter")
      o.max_iter = std::atoi(next());
    else if (a == "--config")
      o.config_path = next();
    else if (a == "--no-arm-motion")
      o.arm_motion = false;
    else if (a == "--no-payload")
      o.payload = false;
    else if (a == "--no-ipopt")
      o.run_ipopt = false;
    else if (a == "--drive")
      o.drive = next();
    else if (a == "--horizons") horizons_arg = next();
    else if (a == "--horizon-duration")
      o.horizon_duration = std::atof(next());
    else if (a == "--trace")
      o.trace_path = next();
    else if (a == "--simplified-newton")
      o.simplified_newton = std::atof(next());
    else if (a == "--recursion-repeats")
      o.recursion_repeats = std::atoi(next());
    else Usage(argv[0]);
  }
  if (!o.drive.empty() && o.drive != "ipopt" && o.drive != "riccati") Usage(argv[0]);
  for (std::size_t pos = 0; pos < horizons_arg.size();) {
    const std::size_t end = std::min(horizons_arg.find(',', pos), horizons_arg.size());
    const int n = std::atoi(horizons_arg.substr(pos, end - pos).c_str());
    if (n > 0) o.horizons.push_back(n);
    pos = end + 1;
  }
  return o;
}

// The configuration with the command line's overrides (iteration cap, simplified Newton, driving solver).
void ApplyOverrides(const Options& o, NmpcConfig& cfg) {
  if (o.max_iter > 0) {
    cfg.ipopt.max_iterations = o.max_iter;
    cfg.riccati.max_iterations = o.max_iter;
  }
  if (o.simplified_newton >= 0.0) cfg.riccati.simplified_newton_below = o.simplified_newton;
  if (!o.drive.empty()) cfg.solver = o.drive == "riccati" ? NmpcSolverType::kRiccati : NmpcSolverType::kIpopt;
}

ClosedLoopScenario MakeScenario(const Options& o) {
  ClosedLoopScenario s;
  s.duration = o.duration;
  s.velocity = Vec3(o.velocity, 0.0, 0.0);
  s.arm_motion = o.arm_motion;
  s.payload_time = o.payload ? 0.5 * o.duration : -1.0;
  s.payload_mass = 1.0;
  s.position_noise = 1e-4;
  s.seed = o.seed;
  return s;
}

using Phase = RiccatiNmpcSolver::Stats::Phase;
constexpr std::array<const char*, Phase::kNumPhases> kPhaseNames = {
    "setup",     "evaluation", "kkt_error", "hessian",     "build_matrices",
    "factorize", "probe",      "corrector", "line_search", "finish"};

// The Riccati solver's own counters (RiccatiNmpcSolver::Stats), summed over the solves, then the means
// (householder stays the total).
struct RiccatiTotals {
  double factorizations = 0.0, simplified = 0.0, backtracks = 0.0, householder = 0.0, probes_skipped = 0.0;
  std::array<double, Phase::kNumPhases> phase_ms{};
  double phase_total = 0.0;  // of the means

  void Add(const RiccatiNmpcSolver::Stats& st) {
    factorizations += st.riccati_factorizations;
    simplified += st.simplified_newton_steps;
    probes_skipped += st.probes_skipped;
    backtracks += st.line_search_backtracks;
    householder += st.householder_stages;
    for (int i = 0; i < Phase::kNumPhases; ++i) phase_ms[i] += st.phase_ms[i];
  }
  void ToMeans(int n) {
    factorizations /= std::max(1, n);
    simplified /= std::max(1, n);
    probes_skipped /= std::max(1, n);
    backtracks /= std::max(1, n);
    phase_total = 0.0;
    for (double& v : phase_ms) {
      v /= std::max(1, n);
      phase_total += v;
    }
  }
};

// --trace: one CSV line per cycle.
void WriteTraceHeader(FILE* trace) {
  std::fprintf(
      trace,
      "solve,time_s,contact_changes,ipopt_ms,ipopt_iterations,riccati_ms,riccati_iterations,"
      "factorizations,backtracks,regularization,mu,kkt_error,dual_infeasibility,primal_infeasibility,"
      "complementarity,status,kkt_error_0,kkt_error_1,kkt_error_2,kkt_error_3,dual_2,primal_2,compl_2\n");
}

void WriteTraceLine(FILE* trace, int n, double time, const NmpcProblem& problem, const Series* ipopt,
                    const SolveInfo& b, const RiccatiNmpcSolver::Stats& st) {
  const int N = problem.dims().N;
  // Contact switches inside the horizon (k → k + 1) and against the previous cycle's shifted schedule.
  int changes = 0;
  for (int k = 0; k + 1 < N; ++k)
    for (int l = 0; l < kNumFeet; ++l)
      changes += problem.stage(k).contact[l] != problem.stage(k + 1).contact[l];
  std::fprintf(trace, "%d,%.4f,%d,%.4f,%d,%.4f,%d,%d,%d,%.3e,%.3e,%.3e,%.3e,%.3e,%.3e,%s", n, time, changes,
               ipopt != nullptr ? ipopt->ms.back() : 0.0,
               ipopt != nullptr ? static_cast<int>(ipopt->iters.back()) : 0, b.solve_ms, b.iterations,
               st.riccati_factorizations, st.line_search_backtracks, st.regularization, st.mu, st.kkt_error,
               st.dual_infeasibility, st.primal_infeasibility, st.complementarity, ToString(b.status));
  // E at the first iterates (blank past the last), and the parts of E at iterate 2.
  for (int i = 0; i < 4; ++i) {
    if (i < st.history_size)
      std::fprintf(trace, ",%.3e", st.history[i].kkt_error);
    else
      std::fprintf(trace, ",");
  }
  if (st.history_size > 2)
    std::fprintf(trace, ",%.3e,%.3e,%.3e", st.history[2].dual_infeasibility,
                 st.history[2].primal_infeasibility, st.history[2].complementarity);
  else
    std::fprintf(trace, ",,,");
  std::fprintf(trace, "\n");
}

// The closed-loop sequence with both solvers on every cycle's problem.
struct SequenceResult {
  Dims d;
  Series si, sr;
  RiccatiTotals totals;
  RiccatiRecursion snapshot;  // the Newton system of the mid-run solve
  double max_tilt = 0.0, max_height_error = 0.0;
  int n = 0, total = 0;
  bool ok = false;
  bool malloc_tuned = false;
  explicit SequenceResult(const Dims& dims) : d(dims), snapshot(dims.N) {}
};

SequenceResult RunBothSolvers(const Options& o, const NmpcRobot& robot, const NmpcConfig& cfg,
                              const ClosedLoopScenario& s) {
  ClosedLoop loop(robot, cfg);
  NmpcProblem& problem = loop.problem();
  const Dims d = problem.dims();
  IpoptNmpcSolver ipopt(problem, cfg.ipopt);
  RiccatiNmpcSolver riccati(problem, cfg.riccati);
  Solution ic(d), iw(d), rc(d), rw(d);
  bool have_i = false, have_r = false;
  SequenceResult res(d);
  res.si.name = "ipopt-3.11.9-mumps";
  res.sr.name = "riccati-ipm";
  res.total = static_cast<int>(o.duration * 60.0 + 0.5);
  FILE* trace = o.trace_path.empty() ? nullptr : std::fopen(o.trace_path.c_str(), "w");
  if (trace != nullptr) WriteTraceHeader(trace);
  res.ok = loop.Run(s, [&](const ClosedLoopSample& x) {
    if (o.run_ipopt) {
      const SolveInfo& a = ipopt.Solve(have_i ? &iw : nullptr, ic);
      res.si.Add(a);
      if (a.valid) {
        ShiftSolution(ic, iw);
        have_i = true;
      }
    }
    const SolveInfo& b = riccati.Solve(have_r ? &rw : nullptr, rc);
    res.sr.Add(b);
    res.totals.Add(riccati.last_stats());
    if (trace != nullptr)
      WriteTraceLine(trace, res.n, x.time, problem, o.run_ipopt ? &res.si : nullptr, b, riccati.last_stats());
    if (b.valid) {
      ShiftSolution(rc, rw);
      have_r = true;
    }
    if (res.n == res.total / 2) res.snapshot = riccati.recursion();
    res.max_tilt = std::max({res.max_tilt, std::abs(x.x(xi::kTheta)), std::abs(x.x(xi::kTheta + 1))});
    res.max_height_error = std::max(res.max_height_error, std::abs(x.height_error));
    ++res.n;
    if (res.n % 10 == 0 || res.n == res.total) {
      std::fprintf(stderr, "\r[%4d/%4d] ipopt %6.2f ms, riccati %6.3f ms   ", res.n, res.total,
                   res.si.ms.empty() ? 0.0 : res.si.ms.back(), res.sr.ms.back());
      std::fflush(stderr);
    }
  });
  std::fprintf(stderr, "\n");
  if (trace != nullptr) std::fclose(trace);
  res.totals.ToMeans(res.n);
  res.malloc_tuned = ipopt.malloc_tuned();
  return res;
}

// The recursion alone: Factorize and Solve of one Newton system, repeated (times in µs).
struct RecursionTimes {
  std::vector<double> factorize_us, solve_us;
};

RecursionTimes TimeRecursion(RiccatiRecursion& snapshot, int repeats) {
  RecursionTimes t;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const RiccatiRecursion::Result r = snapshot.Factorize(/*first_state_fixed=*/true);
    const auto t1 = std::chrono::steady_clock::now();
    snapshot.Solve(StateVector::Zero());
    const auto t2 = std::chrono::steady_clock::now();
    if (r != RiccatiRecursion::Result::kOk) break;  // cannot happen: the solver factorised this system
    t.factorize_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    t.solve_us.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count());
  }
  return t;
}

// The Riccati solver alone on a shorter closed loop at one horizon N.
struct HorizonResult {
  int N = 0, dv = 0;
  Series s;
  bool ok = false;
};

std::vector<HorizonResult> RunHorizons(const Options& o, const NmpcRobot& robot, const NmpcConfig& cfg,
                                       const ClosedLoopScenario& s) {
  std::vector<HorizonResult> hr;
  for (int N : o.horizons) {
    NmpcConfig c = cfg;
    c.horizon = N;
    c.solver = NmpcSolverType::kRiccati;
    ClosedLoop l(robot, c);
    ClosedLoopScenario hs = s;
    hs.duration = o.horizon_duration;
    hs.payload_time = o.payload ? 0.5 * o.horizon_duration : -1.0;
    HorizonResult r;
    r.N = N;
    r.dv = l.problem().dims().num_variables();
    r.s.name = "riccati-ipm N=" + std::to_string(N);
    r.ok = l.Run(hs, [&](const ClosedLoopSample& x) { r.s.Add(x.info); });
    std::fprintf(stderr, "N = %d: %d solves\n", N, static_cast<int>(r.s.n()));
    hr.push_back(std::move(r));
  }
  return hr;
}

// Everything the report prints.
struct Report {
  const Options& o;
  const NmpcConfig& cfg;
  const SequenceResult& seq;
  const RecursionTimes& rt;
  const std::vector<HorizonResult>& hr;
  double ratio() const { return o.run_ipopt && seq.sr.p(0.5) > 0 ? seq.si.p(0.5) / seq.sr.p(0.5) : 0.0; }
};

void PrintJson(const Report& r) {
  using record::Json;
  using record::JsonNumber;
  const int dv = r.seq.d.num_variables(), nc = r.seq.d.num_constraints();
  const RiccatiTotals& t = r.seq.totals;
  Json solvers = Json::array();
  if (r.o.run_ipopt) solvers.push_back(SeriesJson(r.seq.si, dv, nc, r.cfg.ipopt.max_iterations));
  solvers.push_back(SeriesJson(r.seq.sr, dv, nc, r.cfg.riccati.max_iterations));
  Json phases = Json::object();
  for (int i = 0; i < Phase::kNumPhases; ++i) phases[kPhaseNames[i]] = JsonNumber(t.phase_ms[i]);
  Json horizons = Json::array();
  for (const HorizonResult& h : r.hr)
    horizons.push_back({{"N", h.N},
                        {"decision_variables", h.dv},
                        {"solves", static_cast<int>(h.s.n())},
                        {"p50_ms", JsonNumber(h.s.p(0.5))},
                        {"p99_ms", JsonNumber(h.s.p(0.99))},
                        {"max_ms", JsonNumber(h.s.max())},
                        {"iterations_mean", JsonNumber(h.s.it_mean())},
                        {"invalid", h.s.invalid + h.s.late},
                        {"closed_loop_ok", h.ok}});
  const Json j = {{"solvers", solvers},
                  {"ratio_p50", JsonNumber(r.ratio())},
                  {"closed_loop_ok", r.seq.ok},
                  {"drive", ToString(r.cfg.solver)},
                  {"max_tilt_rad", JsonNumber(r.seq.max_tilt)},
                  {"max_height_error_m", JsonNumber(r.seq.max_height_error)},
                  {"seed", r.o.seed},
                  {"riccati_factorizations_mean", JsonNumber(t.factorizations)},
                  {"riccati_simplified_steps_mean", JsonNumber(t.simplified)},
                  {"riccati_backtracks_mean", JsonNumber(t.backtracks)},
                  {"riccati_householder_stages", JsonNumber(t.householder)},
                  {"riccati_simplified_newton_below", JsonNumber(r.cfg.riccati.simplified_newton_below)},
                  {"riccati_probes_skipped_mean", JsonNumber(t.probes_skipped)},
                  {"riccati_phase_ms_mean", phases},
                  {"horizons", horizons},
                  {"recursion",
                   {{"repeats", static_cast<int>(r.rt.factorize_us.size())},
                    {"factorize_us_p50", JsonNumber(Percentile(r.rt.factorize_us, 0.5))},
                    {"factorize_us_p99", JsonNumber(Percentile(r.rt.factorize_us, 0.99))},
                    {"solve_us_p50", JsonNumber(Percentile(r.rt.solve_us, 0.5))},
                    {"solve_us_p99", JsonNumber(Percentile(r.rt.solve_us, 0.99))}}}};
  std::printf("%s\n", record::DumpJson(j).c_str());
}

// The Riccati solver's counters and phase times (text report).
void PrintTextRiccatiTotals(const Report& r) {
  const RiccatiTotals& t = r.seq.totals;
  // One factorisation per exact iteration; beyond that, inertia corrections (re-factorisations with δ > 0).
  const double inertia_corrections = t.factorizations - (r.seq.sr.it_mean() - t.simplified);
  std::printf(
      "    Riccati factorisations per solve %.2f (inertia corrections %.2f), simplified "
      "Newton steps per solve %.2f (simplified_newton_below %g), line-search backtracks per solve %.2f, "
      "stages on the Householder basis (D_λ ill conditioned) %.0f in total, Mehrotra probes skipped "
      "(μ at its floor) per solve %.2f\n",
      t.factorizations, std::max(0.0, inertia_corrections), t.simplified,
      r.cfg.riccati.simplified_newton_below, t.backtracks, t.householder, t.probes_skipped);
  std::printf("    Riccati time by phase, mean per solve:");
  for (int i = 0; i < Phase::kNumPhases; ++i)
    std::printf("%s %s %.3f ms (%.0f %%)", i > 0 ? "," : "", kPhaseNames[i], t.phase_ms[i],
                t.phase_total > 0.0 ? 100.0 * t.phase_ms[i] / t.phase_total : 0.0);
  std::printf("\n");
}

void PrintText(const Report& r) {
  const Options& o = r.o;
  const SequenceResult& seq = r.seq;
  std::printf(
      "NMPC benchmark: %d decision variables, %d constraint rows, N = %d, max_iter = %d (both), seed %u\n",
      seq.d.num_variables(), seq.d.num_constraints(), seq.d.N, r.cfg.riccati.max_iterations, o.seed);
  std::printf(
      "scenario: %.1f s closed loop driven by %s, trot at %.2f m/s, arm %s, payload %s; malloc tuned: %s\n",
      o.duration, ToString(r.cfg.solver), o.velocity, o.arm_motion ? "moving" : "fixed",
      o.payload ? "+1 kg at half time" : "none", seq.malloc_tuned ? "yes" : "no");
  std::printf(
      "every cycle both solvers solve the same problem, each warm-started from its own shifted solution\n");
  if (o.run_ipopt) PrintTextSeries(seq.si);
  PrintTextSeries(seq.sr);
  PrintTextRiccatiTotals(r);
  if (o.run_ipopt) std::printf("\n  ratio of medians ipopt / riccati: %.1f\n", r.ratio());
  std::printf("  closed loop: %s, max |roll|,|pitch| %.4f rad, max |height error| %.4f m\n",
              seq.ok ? "ok" : "FAILED", seq.max_tilt, seq.max_height_error);
  if (!r.rt.factorize_us.empty()) {
    std::printf(
        "\n  Riccati recursion alone, the Newton system of solve %d repeated %d times (N = %d): Factorize "
        "p50 %.1f us, p99 %.1f us; Solve p50 %.1f us, p99 %.1f us\n",
        seq.total / 2, static_cast<int>(r.rt.factorize_us.size()), seq.d.N,
        Percentile(r.rt.factorize_us, 0.5), Percentile(r.rt.factorize_us, 0.99),
        Percentile(r.rt.solve_us, 0.5), Percentile(r.rt.solve_us, 0.99));
  }
  if (!r.hr.empty()) {
    std::printf("\n  Riccati solver alone, %.1f s closed loop per horizon\n", o.horizon_duration);
    std::printf("  %4s %6s %7s %9s %9s %9s %8s %8s\n", "N", "vars", "solves", "p50 ms", "p99 ms", "max ms", "it mean",
                "invalid");
    for (const HorizonResult& h : r.hr) {
      std::printf("  %4d %6d %7d %9.3f %9.3f %9.3f %8.2f %8d%s\n", h.N, h.dv, static_cast<int>(h.s.n()),
                  h.s.p(0.5), h.s.p(0.99), h.s.max(), h.s.it_mean(), h.s.invalid + h.s.late,
                  h.ok ? "" : "  (closed loop FAILED)");
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = ParseOptions(argc, argv);
  NmpcConfig cfg;
  NmpcRobot robot;
  try {
    cfg = LoadNmpcConfig(o.config_path);
    robot = MakeNmpcRobot(model::LoadRobotDescription(model::DefaultRobotDescriptionPath()));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "locomanip-bench-nmpc: %s\n", e.what());
    return 1;
  }
  ApplyOverrides(o, cfg);
  const ClosedLoopScenario s = MakeScenario(o);
  SequenceResult seq = RunBothSolvers(o, robot, cfg, s);  // both solvers on the same sequence
  const RecursionTimes rt = TimeRecursion(seq.snapshot, o.recursion_repeats);  // on the mid-run Newton system
  const std::vector<HorizonResult> hr =
      RunHorizons(o, robot, cfg, s);  // the Riccati solver at several horizons
  const Report report{o, cfg, seq, rt, hr};
  if (o.json)
    PrintJson(report);
  else
    PrintText(report);
  return seq.ok ? 0 : 1;
}
