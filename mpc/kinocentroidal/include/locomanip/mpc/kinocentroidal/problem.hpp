// The kino-centroidal baseline NMPC as a solver-independent NLP over z = [x_0 u_0 x_1 … u_{N-1} x_N]
// (N·(16 + 16) + 16 = 272 variables for N = 8; rows per stage: 16 dynamics + 16 friction = 256):
//
//   min  s Σ_{k<N} (‖x_k − x_k^ref‖²_Q + ‖u_k − u_k^ref‖²_R) + s ‖x_N − x_N^ref‖²_P
//   s.t. x_{k+1} − x_k − Ts F(x_k, u_k) = 0                  explicit Euler, model.hpp
//        ±f_x − μ f_z ≤ 0, ±f_y − μ f_z ≤ 0                  stance feet (infinite bounds for swing feet)
//        simple bounds: x_0 = x̂, f_ℓ = 0 for swing feet, f_z ∈ [f_min, f_max] for stance feet, |q̇| ≤ q̇_max
//
// As mpc::NmpcProblem: the constants (model, weights, sparsity) are fixed at construction, the per-cycle
// parameters (x̂, contact mask and points per stage, references) are set before each solve (front_end.hpp),
// and the sparsity does not depend on the contact schedule (swing forces are fixed through their bounds). The
// layout reuses mpc::Dims (nx = nu = 16, n_dyn = 16, n_hol = 0, n_fric = 16) so that mpc::Solution and
// ShiftSolution (mpc/solution.hpp) apply unchanged.
//
// RT class: Set* and Eval* are noexcept and allocation-free; the constructor allocates.
#pragma once

#include <vector>

#include "locomanip/mpc/kinocentroidal/config.hpp"
#include "locomanip/mpc/kinocentroidal/model.hpp"
#include "locomanip/mpc/problem.hpp"
#include "locomanip/mpc/types.hpp"

namespace locomanip::mpc::kinocentroidal {

class KinoProblem {
 public:
  KinoProblem(const KinoModel& model, const KinoConfig& config);
  KinoProblem(const KinoProblem&) = delete;
  KinoProblem& operator=(const KinoProblem&) = delete;

  const Dims& dims() const noexcept { return dims_; }
  const KinoConfig& config() const noexcept { return config_; }
  const KinoModel& model() const noexcept { return model_; }

  // ---- per-cycle parameters ----
  void SetInitialState(const State& x0) noexcept { x0_ = x0; }
  void SetStage(int k, const StageParameters& p) noexcept { stages_[k] = p; }
  void SetReference(int k, const State& x_ref, const Input& u_ref) noexcept {  // k = 0..N (u_ref unused at N)
    x_ref_[k] = x_ref;
    u_ref_[k] = u_ref;
  }
  const State& initial_state() const noexcept { return x0_; }
  const StageParameters& stage(int k) const noexcept { return stages_[k]; }
  const State& reference(int k) const noexcept { return x_ref_[k]; }
  const State& stage_weights() const noexcept { return W_stage_; }

  // ---- NLP evaluation ----
  double EvalObjective(const double* z) const noexcept;
  void EvalObjectiveGradient(const double* z, double* grad) const noexcept;
  void EvalConstraints(const double* z, double* c) const noexcept;
  int jacobian_nonzeros() const noexcept { return static_cast<int>(jac_rows_.size()); }
  void JacobianStructure(int* rows, int* cols) const noexcept;
  void EvalJacobian(const double* z, double* values) const noexcept;
  int hessian_nonzeros() const noexcept { return static_cast<int>(hess_rows_.size()); }  // lower triangle
  void HessianStructure(int* rows, int* cols) const noexcept;
  void EvalHessian(const double* z, double obj_factor, const double* lambda, double* values) const noexcept;
  void VariableBounds(double* lower, double* upper) const noexcept;
  void ConstraintBounds(double* lower, double* upper) const noexcept;

  struct Residuals {
    double dynamics = 0.0, friction = 0.0, bounds = 0.0;
  };
  Residuals EvalResiduals(const double* z) const noexcept;
  // x_k = x̂, the weight spread over the stance feet, q̇ = 0.
  void ColdStartGuess(double* z) const noexcept;

 private:
  StageVector StageAt(const double* z, int k) const noexcept;
  Dims dims_;
  KinoConfig config_;
  const KinoModel& model_;
  State W_stage_, W_terminal_;
  Input W_input_;
  double scale_ = 1.0;
  State x0_ = State::Zero();
  std::vector<StageParameters> stages_;
  std::vector<State> x_ref_;
  std::vector<Input> u_ref_;
  // Local patterns: (row, col) of [∂c_k/∂(x_k,u_k) | ∂c_k/∂x_{k+1}] (cols ≥ 32: the identity) and (i ≥ j) of
  // the stage Hessian; global index lists built from them.
  std::vector<std::pair<int, int>> jac_local_, hess_local_;
  std::vector<int> jac_rows_, jac_cols_, hess_rows_, hess_cols_;
  // Workspace (mutable: evaluation is logically const).
  mutable StageJacobian J_ = StageJacobian::Zero();
  mutable StageHessian H_ = StageHessian::Zero();
};

}  // namespace locomanip::mpc::kinocentroidal
