// The structure-exploiting NMPC solver: a primal-dual interior-point method on NmpcProblem (the same NLP Ipopt
// solves; every function value and derivative comes from NmpcProblem's stage evaluations) whose Newton step is the
// Riccati recursion of riccati_recursion.hpp. Issue #5.
//
// NLP (problem.hpp), z = [x_0 u_0 … u_{N-1} x_N], stage rows c_k ∈ R⁵⁴:
//   min f(z)  s.t.  c_E(z) = 0        (dynamics, 32 rows, and holonomic, 6 rows, per stage)
//                   c_I(z) ≤ c_up      (friction rows of stance feet, linear; swing rows have no bound)
//                   lo ≤ z ≤ up        (x_0 = x̂ and swing forces fixed; f_z ∈ [f_min, f_max]; |τ_arm| ≤ τ_max)
// Fixed variables (lo = up) are removed from the step (Δ = 0); x_0 = x̂ from the first iterate on.
// Slacks s = c_up − c_I > 0; barrier problem with parameter μ:
//   min f(z) − μ Σ ln s_i − μ Σ ln(z_j − lo_j) − μ Σ ln(up_j − z_j)  s.t.  c_E(z) = 0, c_I(z) + s − c_up = 0.
// Multipliers (Ipopt's convention, so that both solvers' Solution duals mean the same):
//   ∇f + J_Eᵀλ_E + J_Iᵀλ_I − z_L + z_U = 0,  λ_I ≥ 0, z_L, z_U ≥ 0.
//
// Newton step (Σ_I = diag(λ_I/s), Σ_L = diag(z_L/(z−lo)), Σ_U = diag(z_U/(up−z)), r_I = c_I + s − c_up):
//   [W + δ1 + J_IᵀΣ_IJ_I + Σ_L + Σ_U   J_Eᵀ] [Δz  ]     [∇f + J_Iᵀ(μ/s + Σ_I r_I) − μ/(z−lo) + μ/(up−z)]
//   [J_E                               0  ] [λ_E⁺] = − [c_E                                               ]
// with W = ∇²_zz(f + λ_Eᵀc_E) (exact Lagrangian Hessian blocks of EvalStageHessian; c_I is linear), then
//   Δs = −r_I − J_IΔz,  Δλ_I = (μ − s∘λ_I − λ_I∘Δs)/s,  Δz_L = (μ − d_L∘z_L − z_L∘Δz)/d_L,  Δz_U likewise.
// Everything but J_E is stage-local, and J_E is the banded dynamics + stage equalities: the system is exactly the
// QP of riccati_recursion.hpp with A_k = −∂c_dyn/∂x_k, B_k = −∂c_dyn/∂u_k, b_k = −c_dyn,k, C_k, D_k, e_k the
// holonomic rows. δ ≥ 0 is the inertia correction: increased (Ipopt's rule) until every reduced stage Hessian is
// positive definite, i.e. the KKT matrix has the inertia of a local minimiser's.
//
// Barrier parameter: Mehrotra's probing rule (Ipopt's "probing" oracle): one extra Riccati SOLVE (no new
// factorisation) with μ = 0 gives the affine step; σ = (μ_aff/μ_avg)³, μ = max(μ_min, σ μ_avg). Once μ is at
// μ_min after a full step (α = 1), it stays there without the probe until a step is cut short.
// Step: fraction to boundary τ = max(0.99, 1 − μ), separate primal (z, s, λ_E) and dual (λ_I, z_L, z_U) step sizes;
// backtracking line search on the ℓ1 merit φ_ν = barrier objective + ν(‖c_E‖₁ + ‖r_I‖₁) with Armijo condition and
// ν ≥ (Dφ_b + ½ max(pᵀW̃p, 0)) / ((1 − ρ)‖c‖₁) (Nocedal & Wright, 18.36), so the step is a descent direction from any
// start (cold start included). Bound multipliers are kept within [μ/(κ d), κ μ/d], κ = 1e10 (Ipopt).
//
// Simplified Newton steps (settings.simplified_newton_below = E_s > 0; off at 0, the default): near the solution
// the next step may reuse the factorisation K(z_f) of an earlier iterate z_f instead of a new Hessian and Riccati
// factorisation (the chord method): K(z_f) Δ = −F(z), with the equality-row gradient corrected by
// (J(z) − J(z_f))ᵀλ so that the residual is the exact one; the error after it is O(‖K(z) − K(z_f)‖ · ‖Δ‖)
// instead of O(‖Δ‖²). Taken when E < E_s, the last step was full (α = 1), μ is at μ_min (the factorisation's
// barrier terms Σ are near final), the previous simplified step (if any) cut E tenfold, and it is not the last
// iteration the cap allows. Measured (bench nmpc, 20 s closed loop): 2.97 → 2.02 factorisations per solve at
// 2.97 → 2.98 iterations; the price is a less accurate exit (mpc/README.md), hence off by default.
//
// Convergence (Ipopt's definition, so that the same tolerance means the same): E = max(‖∇L‖∞ / s_d, ‖c‖∞,
// ‖complementarity‖∞ / s_c) ≤ tol with ‖c‖∞ ≤ constraint_tolerance, ‖∇L‖∞ ≤ 1, complementarity ≤ 1e-4; s_d, s_c as
// Ipopt (s_max = 100). Status: converged / iteration_capped / time_capped (deadline: stop before an iteration that
// would miss it at the mean cost so far) / infeasible (the penalty parameter diverges: no descent on ‖c‖ possible) /
// numerical_failure (no positive-definite regularisation, rank-deficient stage equalities, line search failure) /
// non_finite / constraint_violation / late, exactly as IpoptNmpcSolver; only the first three are ever valid. The
// returned iterate is always finite: trial points with non-finite values are rejected by the line search, and a
// non-finite step ends the solve at the last (finite) iterate.
//
// RT class: the constructor allocates everything; Solve is noexcept and allocation-free (tested). Not thread-safe.
#pragma once

#include <array>
#include <memory>

#include "locomanip/mpc/problem.hpp"
#include "locomanip/mpc/riccati_recursion.hpp"
#include "locomanip/mpc/solution.hpp"

namespace locomanip::mpc {

class RiccatiNmpcSolver {
 public:
  RiccatiNmpcSolver(NmpcProblem& problem, const RiccatiSettings& settings);
  ~RiccatiNmpcSolver();
  RiccatiNmpcSolver(const RiccatiNmpcSolver&) = delete;
  RiccatiNmpcSolver& operator=(const RiccatiNmpcSolver&) = delete;

  // Same contract as IpoptNmpcSolver::Solve: `warm` null → cold start from NmpcProblem::ColdStartGuess; otherwise
  // a shifted previous solution (used when valid, with duals, and settings.warm_start). Returns out.info.
  const SolveInfo& Solve(const Solution* warm, Solution& out) noexcept;

  void set_max_iterations(int n) noexcept;
  void set_deadline_ms(double ms) noexcept;  // ≤ 0: none
  void set_tolerance(double tol, double constraint_tol) noexcept;
  const RiccatiSettings& settings() const noexcept;

  // Details of the last solve (final iterate).
  struct Stats {
    double kkt_error = 0.0;            // E (scaled, as above)
    double dual_infeasibility = 0.0;   // ‖∇L‖∞ (unscaled, free variables)
    double complementarity = 0.0;      // max s∘λ_I, d∘z (μ = 0)
    double primal_infeasibility = 0.0; // max |c_E|, |r_I|
    double mu = 0.0;                   // last barrier parameter
    double regularization = 0.0;       // last δ
    int line_search_backtracks = 0;    // total over the solve
    int riccati_factorizations = 0;
    int simplified_newton_steps = 0;   // iterations on an earlier factorisation (simplified_newton_below)
    int probes_skipped = 0;            // iterations with μ kept at μ_min without the Mehrotra probe
    int householder_stages = 0;        // stages (over all factorisations) whose D_λ needed the orthogonal basis
    // Wall time of the last solve by phase, ms (steady_clock marks between the phases, a few tens of ns each):
    // where a solve's time goes; `locomanip-bench-nmpc` prints the means. kLineSearch includes the fraction to
    // the boundary, the merit function and the update of the iterate.
    enum Phase : uint8_t {
      kSetup, kEvaluation, kKktError, kHessian, kBuildMatrices, kFactorize, kProbe, kCorrector, kLineSearch,
      kFinish, kNumPhases
    };
    std::array<double, kNumPhases> phase_ms{};
    // The convergence measures at each iterate (index 0: the initial point) for the first kHistory iterates:
    // how fast a solve converges, not only where it ended (bench nmpc --trace).
    struct IterateRecord {
      double kkt_error, dual_infeasibility, primal_infeasibility, complementarity;
    };
    static constexpr int kHistory = 12;
    std::array<IterateRecord, kHistory> history{};
    int history_size = 0;
  };
  const Stats& last_stats() const noexcept;
  // The Newton system of the last solve's last iteration (stage data and factors): for benchmarks that time
  // the recursion alone on real NMPC data, and for diagnostics.
  const RiccatiRecursion& recursion() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace locomanip::mpc
