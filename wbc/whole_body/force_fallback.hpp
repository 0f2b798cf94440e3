// The settle's command on a cycle its QP fails (wbc_mode_machine.hpp, mode "settling"): the settle target's
// own balance forces (settle_target.hpp, closed loop on the measured CoM) through the legs' Jacobian
// transpose, a Cartesian PD on the feet still in swing, and the legs' share of the bias forces:
//
//   τ = h_legs(q, v) − Σ_{ℓ∈stance} J_ℓ,legsᵀ f_ℓ + Σ_{ℓ∈swing} J_ℓ,legsᵀ (K_p (p_ℓ,des − p_ℓ) + K_d (ṗ_ℓ,des
//   − ṗ_ℓ))
//
// clamped to the leg joints' effort limits, with f_ℓ first clipped to the friction pyramid (|f_x|, |f_y| ≤ μ
// f_z, f_z ≥ 0). J_ℓ,legs are the leg columns of the foot's world-axes point Jacobian on the full 22-DoF
// model (arm included, so h carries the arm's load on the legs). The leg rows of M v̇ + h = Sᵀ τ + Σ Jᵀ f at v̇
// = 0 give the stance term: the law assumes the legs' own accelerations are small, as in the
// Jacobian-transpose force control of MIT's Cheetah controllers, which run it as their primary stance law.
//
// Why: a QP that fails while the robot settles mid-stride used to hand the robot, feet in the air and trunk
// moving, to the stand controller after max_qp_failures cycles, and the stand controller's joint-space
// interpolation rolled it over (issue #19 point 5, a 4.1 s NMPC SIGSTOP, seed 20). This law needs no solver:
// it cannot fail, and it applies the same wrench the QP was asked to track.
//
// RT class: the constructor throws on a model without the foot frames (setup); Compute is noexcept and
// allocation-free.
#pragma once

#include <Eigen/Core>
#include <array>

#include "locomanip/model/multibody.hpp"
#include "wbc/whole_body/whole_body_controller.hpp"

namespace locomanip::wbc {

struct ForceFallbackConfig {
  double swing_kp = 400.0;  // N/m: swing foot position feedback (our choice: 2 cm of error → 8 N)
  double swing_kd = 10.0;   // N·s/m
  double friction = 0.6;    // μ of the pyramid the forces are clipped to (the NMPC's, as the QP's)
};

class ForceFallback {
 public:
  // Throws std::invalid_argument on negative gains or μ ∉ (0, 2), std::out_of_range on a missing foot frame.
  ForceFallback(const model::Model<double, 16>& robot, const ForceFallbackConfig& config);

  // The leg torques (SDK order FR FL RR RL × hip, thigh, calf) for the state and targets of `in`: q, v,
  // stance, force (stance feet), swing_position / swing_velocity (swing feet). Never throws, never allocates.
  void Compute(const WbcInput& in, Eigen::Matrix<double, 12, 1>* torque) noexcept;

  // The force actually applied at foot `leg` by the last Compute (the clipped f_ℓ; 0 in swing).
  const Eigen::Vector3d& applied_force(int leg) const noexcept {
    return applied_[static_cast<std::size_t>(leg)];
  }

 private:
  model::Model<double, 16> model_;
  model::Data<double, 16> data_;
  ForceFallbackConfig config_;
  std::array<int, 4> foot_frames_{};
  Eigen::Matrix<double, 3, 22> J_foot_ = Eigen::Matrix<double, 3, 22>::Zero();
  std::array<Eigen::Vector3d, 4> applied_ = ZeroFeet();
};

}  // namespace locomanip::wbc
