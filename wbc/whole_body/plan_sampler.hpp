// The NMPC plan (ipc::NmpcPlan) evaluated at the WBC's own time t (paper, Section III-B: "y_des from the NMPC
// plan"). The plan's stage k is at t_k = state_stamp + k·Ts; with τ = (t − state_stamp)/Ts, k = ⌊τ⌋, α = τ − k:
//
//   SRB state   x_des(t) = (1 − α) x_k + α x_{k+1}          (linear between the predicted stages)
//   CoM accel.  p̈_des = (ṗ_{k+1} − ṗ_k)/Ts,  ω̇_des = (ω_{k+1} − ω_k)/Ts   (the derivative of that interpolant)
//   inputs      f_des, u_arm = u_k                            (zero-order hold: the NMPC's discretisation holds
//                                                             u_k over [t_k, t_{k+1}), mpc/stage.hpp)
//
// so the arm torques are held for a stage (1/60 s) and then step to the next stage's torques of the SAME plan
// until a newer plan arrives (wbc/README.md "Arm torques"). Beyond the horizon the last stage is held. Plan
// layouts: mpc/types.hpp.
//
// RT class: noexcept, allocation-free.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "ipc/messages/plan.hpp"

namespace locomanip::wbc {

// Eigen's fixed-size vectors are not zero-initialised: per-foot arrays start from this.
inline std::array<Eigen::Vector3d, 4> ZeroFeet() noexcept {
  const Eigen::Vector3d z = Eigen::Vector3d::Zero();
  return {z, z, z, z};
}

struct PlanSample {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();          // SRB CoM (world)
  Eigen::Vector3d v = Eigen::Vector3d::Zero();          // ṗ
  Eigen::Vector3d a = Eigen::Vector3d::Zero();          // p̈
  Eigen::Vector3d theta = Eigen::Vector3d::Zero();      // ZYX Euler (roll, pitch, yaw)
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();      // world angular velocity
  Eigen::Vector3d omega_dot = Eigen::Vector3d::Zero();  // world angular acceleration
  std::array<Eigen::Vector3d, 4> force = ZeroFeet();               // f_ℓ (world), FR FL RR RL
  Eigen::Vector4d tau_arm = Eigen::Vector4d::Zero();    // u_arm (N·m)
  // λ_int = (f_int, τ_int): the wrench the arm exerts on the SRB at Bo, world axes (mpc/types.hpp ui::kFint)
  Eigen::Matrix<double, 6, 1> lambda_int = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Vector4d q_arm = Eigen::Vector4d::Zero();      // predicted arm joints q_s
  Eigen::Vector4d qd_arm = Eigen::Vector4d::Zero();
  uint8_t contact = 0x0f;                               // the plan's contact bits at stage k
  double age_s = 0.0;                                   // t − state_stamp
  bool beyond_horizon = false;                          // t ≥ state_stamp + N·Ts (last stage held)
};

// Returns false (out untouched) if the plan has no stages or Ts ≤ 0 or t is before the plan's stamp by more
// than one stage (a plan from the future means a clock mix-up).
bool SamplePlan(const ipc::NmpcPlan& plan, int64_t t_ns, PlanSample* out) noexcept;

}  // namespace locomanip::wbc
