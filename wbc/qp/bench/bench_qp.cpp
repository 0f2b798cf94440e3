// locomanip-bench-qp: times DenseQpSolver::Solve on seeded sequences of WBC-shaped QPs (paper eq. (12)), cold
// (warm start reset before every solve) and warm (the previous cycle's active set), and Ipopt on the same QPs
// in the same run as the reference. Prints p50/p99/max in µs, iterations and the ratio of medians; --json for
// a machine-readable summary.
//
//   locomanip-bench-qp [--cycles N] [--ipopt-every K] [--seed S] [--json]
//
// A sequence is a trot at 500 Hz: the swing pair alternates every 100 cycles (0.2 s steps), so n and the rows
// change at every touchdown and the warm start must survive re-indexed constraints.
#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "testing/ipopt_qp.hpp"
#include "testing/random_qp.hpp"

namespace {

using locomanip::wbc::DenseQpSolver;
using locomanip::wbc::QpDims;
using locomanip::wbc::QpProblem;
using locomanip::wbc::QpStatus;
using locomanip::wbc::testing::ConstructedQpConfig;
using locomanip::wbc::testing::IpoptQpSolver;
using locomanip::wbc::testing::WbcQpConfig;
using locomanip::wbc::testing::WbcQpGenerator;
using Clock = std::chrono::steady_clock;

struct Stats {
  double p50 = 0, p99 = 0, max = 0, mean = 0;
  std::size_t count = 0;
};

Stats Summarise(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return v[std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5))]; };
  s.p50 = at(0.5);
  s.p99 = at(0.99);
  s.max = v.back();
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / v.size();
  s.count = v.size();
  return s;
}

struct CaseResult {
  std::string name;
  int n_min = 1 << 30, n_max = 0, eq_max = 0, ineq_max = 0;
  std::vector<double> cold_us, warm_us, ipopt_us, cold_it, warm_it, ipopt_it, active;
  int failures = 0;        // our solver not kOptimal
  int ipopt_failures = 0;  // Ipopt not solved
  double worst_rel_diff = 0;  // ‖z − z_ipopt‖∞ / max(1, ‖z_ipopt‖∞) over the Ipopt-checked cycles
};

double Micros(Clock::duration d) { return std::chrono::duration<double, std::micro>(d).count(); }

// One sequence: `cycles` consecutive WBC QPs at 2 ms spacing.
CaseResult RunWbcCase(const std::string& name, WbcQpConfig cfg, int cycles, int ipopt_every, std::uint64_t seed) {
  CaseResult out;
  out.name = name;
  const QpDims cap = WbcQpGenerator::Capacity();
  DenseQpSolver cold, warm;
  cold.Configure(cap);
  warm.Configure(cap);
  QpProblem problem(cap);
  IpoptQpSolver ipopt;
  WbcQpGenerator gen(cfg, seed);
  for (int k = 0; k < cycles; ++k) {
    gen.set_swing_mask(((k / 100) % 2) == 0 ? 0b0110 : 0b1001);
    gen.Fill(problem);
    out.n_min = std::min(out.n_min, problem.num_variables());
    out.n_max = std::max(out.n_max, problem.num_variables());
    out.eq_max = std::max(out.eq_max, problem.num_equalities());
    out.ineq_max = std::max(out.ineq_max, problem.num_inequalities());

    cold.ResetWarmStart();
    auto t0 = Clock::now();
    const auto& rc = cold.Solve(problem);
    auto t1 = Clock::now();
    out.cold_us.push_back(Micros(t1 - t0));
    out.cold_it.push_back(rc.iterations);

    t0 = Clock::now();
    const auto& rw = warm.Solve(problem);
    t1 = Clock::now();
    out.warm_us.push_back(Micros(t1 - t0));
    out.warm_it.push_back(rw.iterations);
    out.active.push_back(static_cast<double>(rw.active.size()));
    if (rc.status != QpStatus::kOptimal || rw.status != QpStatus::kOptimal) ++out.failures;

    if (ipopt_every > 0 && k % ipopt_every == 0) {
      const auto ref = ipopt.Solve(problem);
      out.ipopt_us.push_back(ref.seconds * 1e6);
      out.ipopt_it.push_back(ref.iterations);
      if (!ref.solved) {
        ++out.ipopt_failures;
      } else {
        const double d = (rw.z() - ref.z).lpNorm<Eigen::Infinity>() / std::max(1.0, ref.z.lpNorm<Eigen::Infinity>());
        out.worst_rel_diff = std::max(out.worst_rel_diff, d);
      }
    }
    gen.Advance(0.002);
  }
  return out;
}

// Independent dense random QPs (no sequence: warm = cold), n = 60, 30 equalities, 40 two-sided rows + box.
CaseResult RunDenseCase(int count, int ipopt_every, std::uint64_t seed) {
  CaseResult out;
  out.name = "dense-random n=60";
  const QpDims cap{60, 30, 40};
  DenseQpSolver solver;
  solver.Configure(cap);
  QpProblem problem(cap);
  IpoptQpSolver ipopt;
  ConstructedQpConfig cfg;
  cfg.n = 60;
  cfg.n_eq = 30;
  cfg.n_ineq = 40;
  cfg.n_box = 20;
  cfg.strongly_active = 10;
  for (int k = 0; k < count; ++k) {
    locomanip::wbc::testing::MakeConstructedQp(cfg, seed + k, problem);
    out.n_min = out.n_max = 60;
    out.eq_max = 30;
    out.ineq_max = 40;
    solver.ResetWarmStart();
    auto t0 = Clock::now();
    const auto& r = solver.Solve(problem);
    auto t1 = Clock::now();
    out.cold_us.push_back(Micros(t1 - t0));
    out.cold_it.push_back(r.iterations);
    out.active.push_back(static_cast<double>(r.active.size()));
    if (r.status != QpStatus::kOptimal) ++out.failures;
    if (ipopt_every > 0 && k % ipopt_every == 0) {
      const auto ref = ipopt.Solve(problem);
      out.ipopt_us.push_back(ref.seconds * 1e6);
      out.ipopt_it.push_back(ref.iterations);
      if (!ref.solved) {
        ++out.ipopt_failures;
      } else {
        const double d = (r.z() - ref.z).lpNorm<Eigen::Infinity>() / std::max(1.0, ref.z.lpNorm<Eigen::Infinity>());
        out.worst_rel_diff = std::max(out.worst_rel_diff, d);
      }
    }
  }
  return out;
}

void PrintStatsRow(const char* label, const Stats& t, const Stats& it) {
  std::printf("  %-6s p50 %8.1f  p99 %8.1f  max %8.1f µs   iterations mean %5.2f max %3.0f   (%zu solves)\n", label,
              t.p50, t.p99, t.max, it.mean, it.max, t.count);
}

// Keys in the order written (ordered_json); a non-finite number is written as null.
nlohmann::ordered_json StatsJson(const Stats& t, const Stats& it) {
  return {{"p50_us", t.p50},
          {"p99_us", t.p99},
          {"max_us", t.max},
          {"mean_us", t.mean},
          {"iterations_mean", it.mean},
          {"iterations_max", it.max},
          {"solves", static_cast<std::uint64_t>(t.count)}};
}

}  // namespace

int main(int argc, char** argv) {
  int cycles = 2000;
  int ipopt_every = 10;
  std::uint64_t seed = 1;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "locomanip-bench-qp: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--cycles") {
      cycles = std::atoi(next());
    } else if (a == "--ipopt-every") {
      ipopt_every = std::atoi(next());
    } else if (a == "--seed") {
      seed = std::strtoull(next(), nullptr, 10);
    } else if (a == "--json") {
      json = true;
    } else if (a == "--help" || a == "-h") {
      std::printf("usage: locomanip-bench-qp [--cycles N] [--ipopt-every K (0: no Ipopt)] [--seed S] [--json]\n");
      return 0;
    } else {
      std::fprintf(stderr, "locomanip-bench-qp: unknown argument '%s' (try --help)\n", a.c_str());
      return 2;
    }
  }
  if (cycles <= 0 || ipopt_every < 0) {
    std::fprintf(stderr, "locomanip-bench-qp: --cycles must be > 0 and --ipopt-every >= 0\n");
    return 2;
  }
  // As the real-time processes do at start-up: keep freed heap in the process (helps Ipopt; platform.md).
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);

  std::vector<CaseResult> cases;
  WbcQpConfig base;  // q̈ eliminated: n = 36 in a trot
  cases.push_back(RunWbcCase("wbc n=36 (q̈ eliminated)", base, cycles, ipopt_every, seed));
  WbcQpConfig keep = base;  // q̈ kept: n = 54, 42 equalities
  keep.keep_qdd = true;
  cases.push_back(RunWbcCase("wbc n=54 (q̈ kept)", keep, cycles, ipopt_every, seed));
  WbcQpConfig tight = base;  // tight torque limits and friction: many active rows
  tight.torque_limit = 8.0;
  tight.mu = 0.3;
  cases.push_back(RunWbcCase("wbc n=36 tight limits", tight, cycles, ipopt_every, seed));
  WbcQpConfig tight_keep = tight;
  tight_keep.keep_qdd = true;
  cases.push_back(RunWbcCase("wbc n=54 tight limits", tight_keep, cycles, ipopt_every, seed));
  cases.push_back(RunDenseCase(std::max(1, cycles / 4), ipopt_every > 0 ? std::max(1, ipopt_every / 4) : 0, seed));

  if (json) {
    nlohmann::ordered_json j = {{"benchmark", "wbc_qp"}, {"cycles", cycles}, {"seed", seed}};
    j["cases"] = nlohmann::ordered_json::array();
    for (const auto& c : cases) {
      nlohmann::ordered_json o = {{"name", c.name},
                                  {"n_min", c.n_min},
                                  {"n_max", c.n_max},
                                  {"equalities_max", c.eq_max},
                                  {"inequalities_max", c.ineq_max},
                                  {"active_mean", Summarise(c.active).mean}};
      o["cold"] = StatsJson(Summarise(c.cold_us), Summarise(c.cold_it));
      if (!c.warm_us.empty()) o["warm"] = StatsJson(Summarise(c.warm_us), Summarise(c.warm_it));
      if (!c.ipopt_us.empty()) {
        o["ipopt"] = StatsJson(Summarise(c.ipopt_us), Summarise(c.ipopt_it));
        const double ours = Summarise(c.warm_us.empty() ? c.cold_us : c.warm_us).p50;
        o["ipopt_over_ours_median_ratio"] = Summarise(c.ipopt_us).p50 / ours;
        o["worst_relative_difference_to_ipopt"] = c.worst_rel_diff;
      }
      o["failures"] = c.failures;
      o["ipopt_failures"] = c.ipopt_failures;
      j["cases"].push_back(std::move(o));
    }
    std::printf("%s\n", j.dump().c_str());
    return 0;
  }
  std::printf("locomanip-bench-qp: %d cycles per WBC sequence (500 Hz trot), seed %llu, Ipopt every %d\n", cycles,
              static_cast<unsigned long long>(seed), ipopt_every);
  for (const auto& c : cases) {
    std::printf("%s: n %d..%d, ≤ %d equalities, ≤ %d inequality rows, %.1f active on average\n", c.name.c_str(),
                c.n_min, c.n_max, c.eq_max, c.ineq_max, Summarise(c.active).mean);
    PrintStatsRow("cold", Summarise(c.cold_us), Summarise(c.cold_it));
    if (!c.warm_us.empty()) PrintStatsRow("warm", Summarise(c.warm_us), Summarise(c.warm_it));
    if (!c.ipopt_us.empty()) {
      PrintStatsRow("ipopt", Summarise(c.ipopt_us), Summarise(c.ipopt_it));
      const double ours = Summarise(c.warm_us.empty() ? c.cold_us : c.warm_us).p50;
      std::printf("  Ipopt / ours (medians): %.0f×   worst ‖z − z_ipopt‖∞ / max(1, ‖z_ipopt‖∞) = %.1e\n",
                  Summarise(c.ipopt_us).p50 / ours, c.worst_rel_diff);
    }
    if (c.failures || c.ipopt_failures) {
      std::printf("  FAILURES: ours %d, Ipopt %d\n", c.failures, c.ipopt_failures);
    }
  }
  return 0;
}
