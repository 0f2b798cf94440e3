// The WBC's own target while it settles without a plan (wbc_mode_machine.hpp, mode "settling"): every foot
// that is down stays down, every foot in swing finishes the swing the gait schedule gave it and then stays
// down, and the trunk brakes from the last tracked velocity to rest with a first-order decay:
//
//   s = t − t₀,  v(t) = v₀ e^{−s/τ},  p(t) = p₀ + v₀ τ (1 − e^{−s/τ}),  a(t) = −v₀/τ e^{−s/τ}   (horizontal)
//   z = z₀, roll = pitch = 0, yaw = yaw₀, ω = ω̇ = 0
//   f_ℓ = (0, 0, m g / n) for each of the n feet down (m: the whole robot), 0 in swing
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
};

class SettleTarget {
 public:
  SettleTarget() = default;
  // total_mass: the whole robot (kg), gravity: |g| (m/s²). Throws std::invalid_argument on τ ≤ 0 or a mass ≤
  // 0.
  SettleTarget(const mpc::GaitSchedule& gait, double total_mass, double gravity, const SettleConfig& config);

  // Begin at t0 from the last tracked target `from` with the schedule's contact mask at t0.
  void Start(double t0, const PlanSample& from, const mpc::ContactMask& stance_at_t0) noexcept;
  // The feet down at t: those down at t0 and those whose scheduled swing has ended.
  mpc::ContactMask StanceAt(double t) const noexcept;
  bool AllStance(double t) const noexcept;
  // The target at t ≥ t0 (contact bits in out->contact).
  void Sample(double t, PlanSample* out) const noexcept;

  double start_time() const noexcept { return t0_; }

 private:
  mpc::GaitSchedule gait_;
  double weight_ = 0.0, tau_ = 0.2;
  double t0_ = 0.0;
  PlanSample from_;
  std::array<double, 4> touchdown_{};  // −∞ for a foot down at t0
};

}  // namespace locomanip::wbc
