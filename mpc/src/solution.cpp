#include "locomanip/mpc/solution.hpp"

namespace locomanip::mpc {

const char* ToString(SolveStatus s) noexcept {
  switch (s) {
    case SolveStatus::kNotSolved: return "not_solved";
    case SolveStatus::kConverged: return "converged";
    case SolveStatus::kIterationCapped: return "iteration_capped";
    case SolveStatus::kTimeCapped: return "time_capped";
    case SolveStatus::kInfeasible: return "infeasible";
    case SolveStatus::kNumericalFailure: return "numerical_failure";
    case SolveStatus::kNonFinite: return "non_finite";
    case SolveStatus::kConstraintViolation: return "constraint_violation";
    case SolveStatus::kLate: return "late";
  }
  return "unknown";
}

namespace {
// Stage shift of a vector laid out like z: [s_0 s_1 … s_{N-1} x_N] with s_k = (x_k, u_k) of length nx + nu.
void ShiftStages(const Eigen::VectorXd& in, Eigen::VectorXd& out, int N, int stage, int tail) noexcept {
  const int n_shift = (N - 1) * stage;
  out.head(n_shift + tail) = in.segment(stage, n_shift + tail);  // s_k ← s_{k+1}, x_{N-1} ← x_N
  out.segment(n_shift + tail, stage - tail) = in.segment(n_shift + tail, stage - tail);  // u_{N-1} repeated
  out.tail(tail) = in.tail(tail);                                                          // x_N repeated
}
}  // namespace

void ShiftSolution(const Solution& in, Solution& out) noexcept {
  const Dims& d = in.dims;
  const int stage = d.nx + d.nu;
  ShiftStages(in.z, out.z, d.N, stage, d.nx);
  ShiftStages(in.z_L, out.z_L, d.N, stage, d.nx);
  ShiftStages(in.z_U, out.z_U, d.N, stage, d.nx);
  // Rows: stage blocks of equal length; the last block is repeated.
  const int rows = d.n_dyn + d.n_hol + d.n_fric;
  out.lambda.head((d.N - 1) * rows) = in.lambda.segment(rows, (d.N - 1) * rows);
  out.lambda.tail(rows) = in.lambda.tail(rows);
  out.has_duals = in.has_duals;
  out.continued_iterate = in.continued_iterate;
  out.info = in.info;
}

void RecordViolation(double constraint_violation, double holonomic_drift, double max_violation,
                     SolveInfo& info) noexcept {
  info.constraint_violation = constraint_violation;
  info.holonomic_drift = holonomic_drift;
  if (IsAcceptable(info.status) && !(constraint_violation <= max_violation)) {
    info.status = SolveStatus::kConstraintViolation;
  }
}

void FinishSolveInfo(double deadline_ms, SolveInfo& info) noexcept {
  if (deadline_ms > 0.0 && info.solve_ms > deadline_ms && IsAcceptable(info.status)) info.status = SolveStatus::kLate;
  info.valid = IsAcceptable(info.status);
}

}  // namespace locomanip::mpc
