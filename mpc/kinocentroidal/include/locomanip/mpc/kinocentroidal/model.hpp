// The kino-centroidal model of the baseline NMPC (Sleiman et al., "A Unified MPC Framework for Whole-Body
// Dynamic Locomotion and Manipulation", RA-L 2021, as Sambhus et al. Section IV-D use it): centroidal
// momentum dynamics with the full kinematics of the base and the arm. The legs are folded into the base at
// the nominal stance (the trunk + legs body of model::SrbParameters welded to the trunk), so the kinematic
// tree is trunk + 4 arm joints.
//
// Per stage (README.md "Formulation" has the equations):
//   x = (v_G, k̄, p, θ, q) ∈ R¹⁶   v_G = l/M CoM velocity, k̄ = k_G/M angular momentum about the CoM per unit
//   mass
//                                  (world axes), p trunk origin (world), θ trunk ZYX Euler angles (continuous
//                                  yaw), q the 4 arm joint angles
//   u = (f_FR, f_FL, f_RR, f_RL, q̇) ∈ R¹⁶   GRFs (world) and arm joint velocities
//   ẋ = ( Σf/M + g,  Σ(r_ℓ − c_W) × f_ℓ / M,  R v_o,  E_B(θ)⁻¹ ω,  q̇ )
// with the base twist (ω, v_o in trunk axes) from the centroidal momentum matrix A_G = [A_b A_j] of the tree:
//   ω = M I_G⁻¹ (Rᵀk̄ − Ā_k q̇),  v_o = Rᵀv_G − Ā_l q̇ − ω × c,   c_W = p + R c
// where c(q), I_G(q), Ā_k = A_k/M, Ā_l = A_l/M are the CoM, locked inertia and arm columns of A_G in the
// trunk frame (functions of q only: KinoKinematics).
//
// Derivatives are exact: the nonlinear part of ẋ depends on 23 numbers y = (v_G, k̄, p, θ, q, q̇, F = Σf) only
// (the torque Σ r_ℓ × f_ℓ is linear in f); it is differentiated with forward-mode Eigen::AutoDiffScalar
// (first order) and forward-over-forward (Lagrangian Hessian), with the q-dependent kinematics differentiated
// separately over q (4 partials) and lifted into the 23-variable numbers, so the rigid-body algorithms never
// run on 23-partial scalars.
//
// RT class: construction allocates (models, casts); every Eval* is noexcept and allocation-free.
#pragma once

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include "locomanip/model/description.hpp"
#include "locomanip/model/multibody.hpp"
#include "locomanip/model/srb.hpp"

namespace locomanip::mpc::kinocentroidal {

inline constexpr int kNx = 16;
inline constexpr int kNu = 16;
inline constexpr int kNz = kNx + kNu;
inline constexpr int kNumFeet = 4;
inline constexpr int kNumArmJoints = 4;
inline constexpr int kNumDynamicsRows = kNx;
inline constexpr int kNumFrictionRows = 16;  // 4 pyramid faces per foot
inline constexpr int kNumStageRows = kNumDynamicsRows + kNumFrictionRows;

namespace xi {
inline constexpr int kVG = 0;     // v_G = l/M (world)
inline constexpr int kK = 3;      // k̄ = k_G/M (world)
inline constexpr int kP = 6;      // trunk origin (world)
inline constexpr int kTheta = 9;  // trunk ZYX Euler angles (roll, pitch, yaw)
inline constexpr int kQ = 12;     // arm joints
}  // namespace xi
namespace ui {
inline constexpr int kF = 0;    // f_ℓ = u(3ℓ..3ℓ+2), FR FL RR RL (world)
inline constexpr int kQd = 12;  // arm joint velocities
}  // namespace ui

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec4 = Eigen::Vector4d;
using State = Eigen::Matrix<double, kNx, 1>;
using Input = Eigen::Matrix<double, kNu, 1>;
using StageVector = Eigen::Matrix<double, kNz, 1>;
using StageRows = Eigen::Matrix<double, kNumStageRows, 1>;
using StageJacobian = Eigen::Matrix<double, kNumStageRows, kNz>;  // ∂c_k/∂(x_k, u_k); ∂c_k/∂x_{k+1} = [1; 0]
using StageHessian = Eigen::Matrix<double, kNz, kNz>;
using FootPositions = std::array<Vec3, kNumFeet>;

// Kinematic quantities of the tree in the trunk frame (trunk at the origin, identity orientation), functions
// of q.
template <typename T>
struct KinoKinematics {
  Eigen::Matrix<T, 3, 1> c;      // whole-robot CoM
  Eigen::Matrix<T, 3, 3> I_bar;  // I_G / M: locked inertia about the CoM per unit mass
  Eigen::Matrix<T, 3, 3> I_bar_inv;
  Eigen::Matrix<T, 3, 4> A_k;  // angular-momentum columns of the arm joints / M
  Eigen::Matrix<T, 3, 4> A_l;  // linear-momentum columns / M (= ∂c/∂q)
};

// Base twist and the nonlinear flow terms at y (see the header comment).
inline constexpr int kNy = 23;
namespace yi {
inline constexpr int kVG = 0, kK = 3, kP = 6, kTheta = 9, kQ = 12, kQd = 16, kF = 20;
}

class KinoModel {
 public:
  // Throws model::DescriptionError / std::invalid_argument (arm base not aligned with the trunk).
  explicit KinoModel(const model::RobotDescription& description);

  double mass() const noexcept { return mass_; }  // M: the whole robot (trunk + legs + arm subsystem)
  const Vec3& gravity() const noexcept { return gravity_; }
  const model::SrbParameters& srb() const noexcept { return srb_; }
  // The tree: floating trunk (legs welded at the nominal stance) + the arm, base frame = trunk frame.
  const model::Model<double, 4>& tree() const noexcept { return tree_; }
  const Vec4& velocity_limit() const noexcept { return velocity_limit_; }

  KinoKinematics<double> Kinematics(const Vec4& q) const noexcept;

  // The continuous flow ẋ = F(x, u; r) (r: the contact points; swing feet have f = 0 by the problem's
  // bounds).
  State Flow(const State& x, const Input& u, const FootPositions& feet) const noexcept;
  // Base twist of the trunk at (x, q̇): ω (trunk axes) and ṗ (world).
  void BaseTwist(const State& x, const Vec4& qd, Vec3* omega_T, Vec3* p_dot) const noexcept;
  // Momentum state (v_G, k̄) from a measured trunk twist (ṗ world, ω world) and arm joint rates at pose (θ,
  // q).
  void MomentumFromVelocity(const Vec3& theta, const Vec4& q, const Vec3& p_dot, const Vec3& omega_W,
                            const Vec4& qd, Vec3* v_G, Vec3* k_bar) const noexcept;

  // Stage constraint rows (dynamics, friction) of c_k(x_k, u_k, x_{k+1}) = (x_{k+1} − x_k − Ts F, pyramid)
  // and their exact derivatives: J = ∂c_k/∂(x_k, u_k), H = ∇²_{(x_k,u_k)} λᵀ c_k (the constraint part only).
  void StageRowsAt(const StageVector& s, const State& x_next, const FootPositions& feet, double Ts, double mu,
                   StageRows& c) const noexcept;
  void StageJacobianAt(const StageVector& s, const FootPositions& feet, double Ts, double mu,
                       StageJacobian& J) const noexcept;
  void StageHessianAt(const StageVector& s, double Ts, const StageRows& lambda,
                      StageHessian& H) const noexcept;

 private:
  using Ad4 = Eigen::AutoDiffScalar<Eigen::Matrix<double, 4, 1>>;
  using Ad4x2 = Eigen::AutoDiffScalar<Eigen::Matrix<Ad4, 4, 1>>;
  double mass_ = 0.0;
  Vec3 gravity_ = Vec3(0, 0, -9.81);
  Vec4 velocity_limit_ = Vec4::Zero();
  model::SrbParameters srb_;
  model::Model<double, 4> tree_;
  model::Model<Ad4, 4> tree_ad_;
  model::Model<Ad4x2, 4> tree_ad2_;
  // Workspaces of the rigid-body algorithms (mutable: the Eval* functions are logically const).
  mutable model::Data<double, 4> data_;
  mutable model::Data<Ad4, 4> data_ad_;
  mutable model::Data<Ad4x2, 4> data_ad2_;
};

}  // namespace locomanip::mpc::kinocentroidal
