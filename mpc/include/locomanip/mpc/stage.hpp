// Stage-wise functions of the decomposition NMPC (Sambhus et al., eq. (3), (5), (10), (11)): the discrete
// dynamics x_{k+1} = f(x_k, u_k), the holonomic coupling φ̈ = 0 (Baumgarte-stabilised) and the friction pyramid,
// with their exact first derivatives and the exact Hessian of their multiplier-weighted sum.
//
// Stage rows c_k(x_k, u_k, x_{k+1}) ∈ R^54 (the order below is the row order):
//   [ 0, 32) dynamics   x_{k+1} − x_k − Ts ẋ(x_k, u_k) = 0   (explicit Euler for both subsystems):
//            ṗ = v;  v̇ = (Σ f_ℓ + f_int)/m + g;  θ̇ = A(θ) ω;  ω̇ = I⁻¹(τ_net − ω × I ω)                 eq. (1)–(3)
//            q̇_arm;  q̈_arm = D̄⁻¹ (B u_arm − G(q_arm) − J(q_arm)ᵀ λ_int)                            eq. (4)–(5)
//            D̄ = D(q̂_arm) is frozen over the horizon (a parameter refreshed each cycle), Coriolis dropped,
//            gravity G and Jᵀ(q) λ kept nonlinear (paper, Section IV-A). J = [1 0 0; 0 E_W(θ_b) 0].
//   [32, 38) holonomic  φ̈ + 2α φ̇ + β² φ = 0 with φ = (p + R(θ) d − p_b, θ − θ_b)                 eq. (7)–(10)
//            φ̈_p = p̈ + ω̇ × R d + ω × (ω × R d) − p̈_b        (= the paper's ∂/∂θ(∂(Rd)/∂θ Aω)Aω + … form)
//            φ̈_θ = A ω̇ + Ȧ ω − θ̈_b
//   [38, 54) friction   per foot ℓ: f_x − μ f_z, −f_x − μ f_z, f_y − μ f_z, −f_y − μ f_z  (≤ 0 in stance)
//
// λ_int is the wrench the ARM exerts on the SRB at Bo (model/floating_arm.hpp): the SRB receives +f_int and
// +τ_int + (R d) × f_int (eq. (2)), the arm −λ_int (the −Jᵀλ of eq. (4)). In steady state f_int = M_arm g_W.
//
// RT class: every Eval* is noexcept and allocation-free after construction.
#pragma once

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include "locomanip/mpc/arm_gravity.hpp"
#include "locomanip/mpc/srb_core.hpp"
#include "locomanip/mpc/types.hpp"

namespace locomanip::mpc {

using StageRows = Eigen::Matrix<double, kNumStageRows, 1>;
using StageJacobian = Eigen::Matrix<double, kNumStageRows, kNz>;  // ∂c_k/∂(x_k, u_k); ∂c/∂x_{k+1} = [1; 0]
using StageHessian = Eigen::Matrix<double, kNz, kNz>;

// What a stage needs besides (x_k, u_k): the foot positions r_ℓ (world; meaningful for stance feet), the frozen
// inverse mass matrix and the friction coefficient.
struct StageContext {
  const FootPositions* feet = nullptr;
  const ArmMatrix* D_inv = nullptr;
  double mu = 0.6;
};

// The holonomic constraint and its first derivative at one state (for drift monitoring and the plant).
struct HolonomicResidual {
  Eigen::Matrix<double, 6, 1> phi = Eigen::Matrix<double, 6, 1>::Zero();      // (p + R d − p_b, θ − θ_b)
  Eigen::Matrix<double, 6, 1> phi_dot = Eigen::Matrix<double, 6, 1>::Zero();  // (ṗ + ω × R d − ṗ_b, A ω − θ̇_b)
};
HolonomicResidual EvaluateHolonomic(const StateVector& x, const SrbConstants& c) noexcept;

class StageModel {
 public:
  StageModel(const SrbConstants& constants, const model::Model<double, 4>& arm_model);

  const SrbConstants& constants() const noexcept { return c_; }
  ArmGravity& gravity() noexcept { return gravity_; }

  // c_k(x, u, x_next).
  void EvalConstraints(const StateVector& x, const InputVector& u, const StateVector& x_next, const StageContext& ctx,
                       StageRows& c) noexcept;
  // ∂c_k/∂(x, u) (dense, 54×54; entries outside the structural pattern are exactly zero).
  void EvalJacobian(const StateVector& x, const InputVector& u, const StageContext& ctx, StageJacobian& J) noexcept;
  // ∇²_{(x,u)} (νᵀ c_k) (dense, symmetric, 54×54). The rows of x_{k+1} and the friction rows are linear.
  void EvalHessian(const StateVector& x, const InputVector& u, const StageContext& ctx, const StageRows& nu,
                   StageHessian& H) noexcept;

  // Continuous accelerations of the NMPC model at (x, u): (p̈, ω̇, q̈_arm) (used by the plant and by tests).
  void Accelerations(const StateVector& x, const InputVector& u, const FootPositions& feet, const ArmMatrix& D_inv,
                     Vec3& p_ddot, Vec3& omega_dot, ArmVector& q_ddot) noexcept;

 private:
  using Core = Eigen::Matrix<double, 12, 1>;
  void CoreInput(const StateVector& x, const InputVector& u, const FootPositions& feet, Core& w) const noexcept;
  SrbConstants c_;
  ArmGravity gravity_;
  // EvalJacobian's ∂o/∂(x, u) and ∂q̈/∂(x, u). Zero at construction; every call assigns the same column blocks,
  // so the other columns stay zero without clearing 22 × 54 entries per call.
  Eigen::Matrix<double, 12, kNz> Do_ = Eigen::Matrix<double, 12, kNz>::Zero();
  Eigen::Matrix<double, 10, kNz> Dq_ = Eigen::Matrix<double, 10, kNz>::Zero();
};

}  // namespace locomanip::mpc
