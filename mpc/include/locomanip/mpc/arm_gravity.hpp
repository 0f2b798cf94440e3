// Gravity of the floating-base arm, G(q) of eq. (4), with its exact first and second derivatives, from the
// arm's potential energy.
//
// Gravity is conservative, so in ANY coordinates the generalized gravity force is the gradient of the
// potential:
//   V(q) = −g_Wᵀ (M p_b + R(θ_b) h(q_s)),   h(q_s) = Σ_i m_i c_i^B(q_s)  (first moment about Bo, base axes)
//   G = ∇V,  ∂G/∂q = ∇²V (symmetric),  ∇²(ρᵀG) = Σ_c ρ_c ∂_c ∇²V = ∇³V[ρ].
// With g_W = (0, 0, −g): −R(θ)ᵀ g_W = g (−sin ϑ, cos ϑ sin φ, cos ϑ cos φ) =: u(φ, ϑ), so every partial
// derivative of V factors as (∂^α u) · (∂^β h) with α a multiset of Euler-angle indices and β of joint
// indices. For the serial chain of revolute joints, with a_j, o_j the axis and origin of joint j and w_j =
// Σ_{i ≥ j} m_i (c_i − o_j) the first moment of its subtree about o_j (all in base axes), and sorted indices
// a ≤ b ≤ c:
//   ∂h/∂q_a = a_a × w_a,   ∂²h/∂q_a∂q_b = a_a × (a_b × w_b),   ∂³h/∂q_a∂q_b∂q_c = a_a × (a_b × (a_c × w_c))
// (d/dq_j of a vector carried by joint j's subtree is a_j × ·, and d/dq_j (u × v) = a_j × (u × v) by Jacobi).
// The kinematics (link placements, axes, masses, CoMs) come from model/'s ForwardKinematics on the arm model,
// so a payload added to the model (e.g. in a plant) is picked up. Tests check G and ∂G/∂q against
// model::ComputeArmGravity / model::ArmGravityDerivative and ∇²(ρᵀG) against finite differences.
//
// RT class: Compute is noexcept and allocation-free; the constructor allocates (copies the model).
#pragma once

#include "locomanip/model/algorithms.hpp"
#include "locomanip/model/floating_arm.hpp"
#include "locomanip/mpc/types.hpp"

namespace locomanip::mpc {

class ArmGravity {
 public:
  // Throws std::invalid_argument unless the model is a serial chain base → 1 → 2 → 3 → 4 and gravity is along
  // −z.
  explicit ArmGravity(const model::Model<double, 4>& arm_model);

  // G(q) and ∂G/∂q (row i = ∂G_i/∂q). Remembers its last kCacheSize results: the solvers evaluate the
  // constraints at a trial point and then the Jacobian and the Hessian at the same point once it is
  // accepted, stage by stage, so the Jacobian's gravity and the Hessian's kinematics are found here instead
  // of recomputed (an exact, bitwise-equal reuse).
  void Compute(const ArmVector& q, ArmVector& G, ArmMatrix& dG_dq) noexcept;
  // Also ∇²(ρᵀ G(q)) (10×10, symmetric; zero in the p_b rows/columns and the yaw row/column).
  void Compute(const ArmVector& q, const ArmVector& rho, ArmVector& G, ArmMatrix& dG_dq,
               ArmMatrix& hess) noexcept;

  double arm_mass() const noexcept { return total_mass_; }
  const model::Model<double, 4>& model() const noexcept { return model_; }

 private:
  // The forward-kinematics quantities everything else is formed from (base axes): h, the joint axes a_j and
  // the subtree first moments w_j.
  struct Kinematic {
    Vec3 h = Vec3::Zero();
    std::array<Vec3, 4> axis{};
    std::array<Vec3, 4> moment{};
  };
  struct CacheEntry {
    ArmVector q;
    ArmVector G;
    ArmMatrix dG;
    Kinematic kin;
    bool valid = false;
  };
  void Kinematics(const ArmVector& q) noexcept;  // kin_
  void JointDerivatives() noexcept;              // dh_, d2h_ from kin_
  void Angles(const ArmVector& q) noexcept;      // U_
  void GravityAndJacobian(ArmVector& G, ArmMatrix& dG) const noexcept;
  void SecondDerivative(const ArmVector& rho, ArmMatrix& hess) const noexcept;
  // G and ∂G/∂q of a q not remembered, from its kinematics (which stay in kin_, dh_, d2h_, U_), remembered.
  void EvaluateAndRemember(const ArmVector& q, ArmVector& G, ArmMatrix& dG) noexcept;
  const CacheEntry* Find(const ArmVector& q) const noexcept;
  void Remember(const ArmVector& q, const ArmVector& G, const ArmMatrix& dG) noexcept;
  model::Model<double, 4> model_;
  model::Data<double, 4> data_;
  double total_mass_ = 0.0;
  double g_ = 9.81;
  // Per evaluation: the kinematics, the joint derivatives of h (indices 0..3 = q_s), u's angle derivatives.
  Kinematic kin_;
  std::array<Vec3, 4> dh_{};
  std::array<std::array<Vec3, 4>, 4> d2h_{};
  std::array<std::array<Vec3, 4>, 4> U_{};  // U_[nr][np], nr + np ≤ 3
  // The last results (G, ∂G/∂q and the kinematics they came from), a ring (next_ is the slot written next).
  static constexpr int kCacheSize = 64;
  std::array<CacheEntry, kCacheSize> cache_{};
  int next_ = 0;
};

}  // namespace locomanip::mpc
