// Solver-independent results of an NMPC solve: the primal-dual solution, the status and the statistics.
//
// A solution is `valid` only when the solver converged or stopped at its iteration/time cap with an iterate whose
// every entry is finite and whose constraint violation (unscaled, max-norm, recomputed by the problem itself) is at
// most the configured bound, and it finished before its deadline. Nothing else is ever marked valid.
//
// RT class: Solution is sized once from Dims; ShiftSolution is noexcept and allocation-free.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "locomanip/mpc/types.hpp"

namespace locomanip::mpc {

enum class SolveStatus : uint8_t {
  kNotSolved = 0,        // nothing solved yet
  kConverged,            // KKT tolerance met (or Ipopt's acceptable level)
  kIterationCapped,      // stopped at max_iterations with an acceptable iterate (normal at 10 iterations)
  kTimeCapped,           // stopped early because the next iteration was predicted to miss the deadline; acceptable
  kInfeasible,           // the solver detected (local) infeasibility
  kNumericalFailure,     // step computation / restoration failure, diverging iterates, solver error
  kNonFinite,            // NaN or Inf in the functions or the returned iterate
  kConstraintViolation,  // returned iterate violates a constraint by more than the bound
  kLate,                 // finished after its deadline
};
const char* ToString(SolveStatus s) noexcept;

// The exits whose iterate may be published (before the checks below demote it).
constexpr bool IsAcceptable(SolveStatus s) noexcept {
  return s == SolveStatus::kConverged || s == SolveStatus::kIterationCapped || s == SolveStatus::kTimeCapped;
}

struct SolveInfo {
  SolveStatus status = SolveStatus::kNotSolved;
  bool valid = false;
  int iterations = 0;
  double solve_ms = 0.0;            // wall time of the whole solve call (setup of the solver included)
  double eval_ms = 0.0;             // wall time inside function / derivative evaluation
  int eval_calls = 0;               // number of evaluation callbacks
  double constraint_violation = 0;  // max-norm, unscaled, recomputed at the returned iterate
  double objective = 0.0;
  double holonomic_drift = 0.0;     // max |φ| over x_0..x_N (position-level constraint (7))
  int solver_code = 0;              // the back end's own return code (Ipopt ApplicationReturnStatus)
};

struct Solution {
  Solution() = default;
  explicit Solution(const Dims& d)
      : dims(d),
        z(Eigen::VectorXd::Zero(d.num_variables())),
        lambda(Eigen::VectorXd::Zero(d.num_constraints())),
        z_L(Eigen::VectorXd::Zero(d.num_variables())),
        z_U(Eigen::VectorXd::Zero(d.num_variables())) {}

  Dims dims;
  Eigen::VectorXd z;       // [x_0 u_0 … u_{N-1} x_N]
  Eigen::VectorXd lambda;  // constraint multipliers (row order of problem.hpp)
  Eigen::VectorXd z_L;     // lower-bound multipliers
  Eigen::VectorXd z_U;     // upper-bound multipliers
  bool has_duals = false;
  // An iterate that seeds the next solve although it is not valid: WarmStartChain sets it on the unconverged
  // iterates it hands on under WarmStartSource::kNewestIterate (real-time iterations). Never set on a
  // solver's own output, so no plan is published on its strength.
  bool continued_iterate = false;
  SolveInfo info;

  Eigen::Map<const StateVector> x(int k) const noexcept { return Eigen::Map<const StateVector>(z.data() + dims.x_offset(k)); }
  Eigen::Map<const InputVector> u(int k) const noexcept { return Eigen::Map<const InputVector>(z.data() + dims.u_offset(k)); }
};

// The checks every solver applies to its returned (finite) iterate, shared so that "valid" means the same for all
// of them. RecordViolation: store the violation recomputed from the problem's residuals and the holonomic drift,
// and demote an acceptable exit to kConstraintViolation above `max_violation`. FinishSolveInfo (after solve_ms
// is set): demote an acceptable exit that ended after `deadline_ms` (> 0) to kLate, then set `valid`.
void RecordViolation(double constraint_violation, double holonomic_drift, double max_violation,
                     SolveInfo& info) noexcept;
void FinishSolveInfo(double deadline_ms, SolveInfo& info) noexcept;

// Whether a solver may start from `warm` (the solvers' warm_start setting aside): it has duals and is valid,
// or is an iterate WarmStartChain continues.
inline bool UsableWarmStart(const Solution* warm) noexcept {
  return warm != nullptr && warm->has_duals && (warm->info.valid || warm->continued_iterate);
}

// out = in shifted by one stage (x_k ← x_{k+1}, u_k ← u_{k+1}, the last input and state repeated), primal and dual:
// the warm start of the next cycle. `out` must have the same dims; `in` and `out` must differ.
void ShiftSolution(const Solution& in, Solution& out) noexcept;

}  // namespace locomanip::mpc
