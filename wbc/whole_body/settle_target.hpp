// The WBC's own target while it settles without a plan (wbc_mode_machine.hpp, mode "settling"): every foot
// that is down stays down, every foot in swing finishes the swing the gait schedule gave it and then stays
// down, and the trunk brakes from the last tracked velocity to rest with a first-order decay:
//
//   s = t − t₀,  v(t) = v₀ e^{−s/τ},  p(t) = p₀ + v₀ τ (1 − e^{−s/τ}),  a(t) = −v₀/τ e^{−s/τ}   (horizontal)
//   z = z₀, roll = pitch = 0, yaw = yaw₀, ω = ω̇ = 0
//   f_ℓ: the feet down share the wrench that holds the whole robot's CoM c on the same braking path from
//   where
//        it was at t₀ and levels the trunk, in closed loop on the measured state (a balance controller):
//          F = m (g e_z + c̈_ref + k_p (c_ref − c) + k_d (ċ_ref − ċ)),   τ = k_R e_R − d_R ω   (about c)
//          f = Aᵀ (A Aᵀ + λ I)⁻¹ (F, τ),  A = [I … I; [r_ℓ − c]× …] over the feet down, 0 in swing
//        Why closed loop: the WBC tracks its reference forces with γ₂ = 10⁷, far above its CoM task, so an
//        open-loop weight split let a trunk that was already sinking at the hand-over keep sinking (session
//        12: 0.3 m/s, a fall 0.3 s after the NMPC was killed).
//   arm: the last tracked arm torques and joint targets, velocity 0 (the process adds its hold PD)
//
// τ = 0.2 s stops a 0.5 m/s trot within ~0.1 m, well inside the support of the feet that land. Why a stand
// under the QP rather than the stand controller: see wbc_mode_machine.hpp.
//
// RT class: header declarations; Start and Sample are noexcept and allocation-free.
#pragma once

#include <array>

#include "locomanip/mpc/gait.hpp"
#include "wbc/whole_body/plan_sampler.hpp"

namespace locomanip::wbc {

struct SettleConfig {
  double time_constant_s = 0.2;  // τ of the braking, > 0
  double com_kp = 200.0;         // 1/s²: CoM position feedback of the wrench
  double com_kd = 30.0;          // 1/s
  double rot_kp = 150.0;         // N·m/rad: trunk orientation feedback
  double rot_kd = 15.0;          // N·m·s/rad
};

// The measured state the settle's wrench closes the loop on (world frame).
struct SettleMeasurement {
  Eigen::Vector3d com = Eigen::Vector3d::Zero();           // the whole robot's centre of mass c
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();  // ċ
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // trunk orientation R_WT
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();         // trunk angular velocity
  std::array<Eigen::Vector3d, 4> feet = ZeroFeet();        // contact points
};

class SettleTarget {
 public:
  SettleTarget() = default;
  // total_mass: the whole robot (kg), gravity: |g| (m/s²). Throws std::invalid_argument on τ ≤ 0 or a mass ≤
  // 0.
  SettleTarget(const mpc::GaitSchedule& gait, double total_mass, double gravity, const SettleConfig& config);

  // Begin at t0 from the last tracked target `from` with the schedule's contact mask at t0 and the state
  // then.
  void Start(double t0, const PlanSample& from, const mpc::ContactMask& stance_at_t0,
             const SettleMeasurement& now) noexcept;
  // The feet down at t: those down at t0 and those whose scheduled swing has ended.
  mpc::ContactMask StanceAt(double t) const noexcept;
  bool AllStance(double t) const noexcept;
  // Every foot down and three time constants since the start: the trunk has shed 95 % of its speed.
  bool AtRest(double t) const noexcept { return AllStance(t) && t - t0_ >= 3.0 * config_.time_constant_s; }
  // The target at t ≥ t0 (contact bits in out->contact), its forces closing the loop on `now`.
  void Sample(double t, const SettleMeasurement& now, PlanSample* out) const noexcept;

  double start_time() const noexcept { return t0_; }

 private:
  mpc::GaitSchedule gait_;
  double mass_ = 0.0, gravity_ = 9.81;
  SettleConfig config_;
  double t0_ = 0.0;
  PlanSample from_;
  Eigen::Vector3d com0_ = Eigen::Vector3d::Zero();
  std::array<double, 4> touchdown_{};  // −∞ for a foot down at t0
};

}  // namespace locomanip::wbc
