// The decomposition NMPC (Sambhus et al., eq. (11)) as a solver-independent NLP over z = [x_0 u_0 … u_{N-1}
// x_N]:
//
//   min  s Σ_{k<N} (‖x_k − x_k^ref‖²_Q + ‖u_k‖²_R) + s ‖x_N − x_N^ref‖²_P
//   s.t. c_k(x_k, u_k, x_{k+1}) rows of stage.hpp:  dynamics = 0, holonomic = 0, friction ≤ 0 (stance feet),
//        simple bounds: x_0 = x̂ (measured state), E u_srb = 0 (swing feet), f_z ∈ [f_min, f_max] (stance
//        feet), |u_arm| ≤ τ_max.
//
// The problem is a Model/Data pair in one object: the constants (robot, weights, sizes, sparsity patterns)
// are fixed at construction; the per-cycle parameters (x̂, D̄ = D(q̂_arm), contact mask and foot positions per
// stage, references) are set by the caller (see front_end.hpp) before each solve. Any solver uses it through
// the evaluation functions below (Ipopt: ipopt_solver.hpp; a Riccati/interior-point solver will use the stage
// blocks).
//
// Sparsity: fixed at construction and independent of the contact schedule. A swing foot keeps its columns and
// rows; its force is fixed to 0 through its bounds and its friction rows get infinite bounds. The Jacobian
// and Hessian patterns are the union of the nonzeros of the dense stage blocks at seeded random points with
// every foot in stance (a test asserts that entries outside the pattern are exactly zero).
//
// RT class: Set* and Eval* are noexcept and allocation-free; the constructor allocates.
#pragma once

#include <memory>
#include <vector>

#include "locomanip/mpc/config.hpp"
#include "locomanip/mpc/robot.hpp"
#include "locomanip/mpc/stage.hpp"
#include "locomanip/mpc/types.hpp"

namespace locomanip::mpc {

inline constexpr double kInfinity = 2e19;  // |bound| ≥ 1e19 is "no bound" for Ipopt

// Per-stage parameters: contact mask (the E of eq. (11)) and the stance-foot positions r_ℓ (world).
struct StageParameters {
  ContactMask contact{true, true, true, true};
  FootPositions feet{};
};

class NmpcProblem {
 public:
  NmpcProblem(const NmpcRobot& robot, const NmpcConfig& config);
  NmpcProblem(const NmpcProblem&) = delete;
  NmpcProblem& operator=(const NmpcProblem&) = delete;

  const Dims& dims() const noexcept { return dims_; }
  const NmpcConfig& config() const noexcept { return config_; }
  const SrbConstants& constants() const noexcept { return stage_model_.constants(); }
  StageModel& stage_model() noexcept { return stage_model_; }

  // ---- per-cycle parameters ----
  void SetInitialState(const StateVector& x0) noexcept { x0_ = x0; }
  // D̄ = D(q̂_arm): frozen over the horizon (stored as its inverse). Returns false if D is not positive
  // definite.
  bool SetFrozenMassMatrix(const ArmMatrix& D) noexcept;
  void SetStage(int k, const StageParameters& p) noexcept { stages_[k] = p; }
  void SetReference(int k, const StateVector& x_ref) noexcept { x_ref_[k] = x_ref; }  // k = 0..N
  void SetFrictionCoefficient(double mu) noexcept { mu_ = mu; }

  const StateVector& initial_state() const noexcept { return x0_; }
  const StageParameters& stage(int k) const noexcept { return stages_[k]; }
  const StateVector& reference(int k) const noexcept { return x_ref_[k]; }
  const ArmMatrix& frozen_mass_matrix_inverse() const noexcept { return D_inv_; }
  double friction_coefficient() const noexcept { return mu_; }

  // ---- NLP evaluation (z has dims().num_variables() entries, c has dims().num_constraints()) ----
  double EvalObjective(const double* z) const noexcept;
  void EvalObjectiveGradient(const double* z, double* grad) const noexcept;
  void EvalConstraints(const double* z, double* c) noexcept;
  int jacobian_nonzeros() const noexcept { return static_cast<int>(jac_rows_.size()); }
  void JacobianStructure(int* rows, int* cols) const noexcept;
  // (row, column) of the structural nonzeros of the dense stage Jacobian ∂c_k/∂(x_k, u_k) (the same at every
  // stage).
  const std::vector<std::pair<int, int>>& stage_jacobian_pattern() const noexcept { return jac_local_; }
  void EvalJacobian(const double* z, double* values) noexcept;
  // Lower triangle (row ≥ column) of σ ∇²f + Σ λ_i ∇²c_i.
  int hessian_nonzeros() const noexcept { return static_cast<int>(hess_rows_.size()); }
  void HessianStructure(int* rows, int* cols) const noexcept;
  void EvalHessian(const double* z, double obj_factor, const double* lambda, double* values) noexcept;
  // ---- stage-wise evaluation (for structure-exploiting solvers; the sparse functions above are built on
  // these) ---- c_k(x_k, u_k, x_{k+1}) of stage k < N at z (the rows [row_offset(k), row_offset(k) + 54) of
  // EvalConstraints).
  void EvalStageConstraints(int k, const double* z, StageRows& c) noexcept;
  // Dense ∂c_k/∂(x_k, u_k) of stage k < N at z; ∂c_k/∂x_{k+1} = [1₃₂; 0] always.
  void EvalStageJacobian(int k, const double* z, StageJacobian& J) noexcept;
  // Dense block ∇²_{(x_k,u_k)} (σ f + λ_kᵀ c_k) of stage k < N (lambda_k: the 54 multipliers of stage k's
  // rows).
  void EvalStageHessian(int k, const double* z, double obj_factor, const StageRows& lambda_k,
                        StageHessian& H) noexcept;
  // ∇²_{x_N} (σ f): diagonal (the terminal weight).
  StateVector TerminalHessianDiagonal(double obj_factor) const noexcept {
    return 2.0 * scale_ * obj_factor * W_terminal_;
  }

  void VariableBounds(double* lower, double* upper) const noexcept;
  void ConstraintBounds(double* lower, double* upper) const noexcept;

  // Largest violation of any constraint or bound at z (unscaled, max-norm): |equality| and the excess of
  // inequalities.
  double MaxConstraintViolation(const double* z) noexcept;
  // Per-row-type maxima at z.
  struct Residuals {
    double dynamics = 0.0, holonomic = 0.0, friction = 0.0, bounds = 0.0;
    double phi = 0.0,
           phi_dot = 0.0;  // drift of the position- and velocity-level holonomic constraint over x_0..x_N
  };
  Residuals EvalResiduals(const double* z) noexcept;

  // A feasible-ish initial guess when nothing better exists: x_k = x̂, u_k = static support (weight spread
  // over the stance feet, f_int = arm weight, τ_int and u_arm from the arm's gravity at x̂).
  void ColdStartGuess(double* z) noexcept;

 private:
  void DetectSparsity();
  Dims dims_;
  NmpcConfig config_;
  StageModel stage_model_;
  NmpcRobot robot_;
  StateVector W_stage_, W_terminal_;
  InputVector W_input_;
  double scale_ = 1.0;
  double mu_ = 0.6;

  StateVector x0_ = StateVector::Zero();
  ArmMatrix D_inv_ = ArmMatrix::Identity();
  std::vector<StageParameters> stages_;
  std::vector<StateVector> x_ref_;

  // Local patterns: (row, col) of the dense stage Jacobian and (i ≥ j) of the dense stage Hessian.
  std::vector<std::pair<int, int>> jac_local_, hess_local_;
  std::vector<int> jac_rows_, jac_cols_, hess_rows_, hess_cols_;

  // Workspace (sized once).
  StageRows rows_ = StageRows::Zero();
  std::vector<double> lo_, up_;
  std::unique_ptr<StageJacobian> J_;
  std::unique_ptr<StageHessian> H_;
};

}  // namespace locomanip::mpc
