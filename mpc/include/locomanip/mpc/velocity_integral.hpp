// Integral action on the commanded base velocity, shared by both NMPC formulations (issue #7).
//
// Why: neither NMPC model knows a sustained external force (the unmodelled 24.4 kg cart held by the gripper,
// a drawer's friction, a slope): each plan starts from the measured state and drives the velocity towards the
// command over a 133 ms horizon against a force it does not see, so the achieved speed settles below the
// command (measured, cart_push: 0.12 m/s achieved for 0.3 m/s commanded). The standard cure is integral
// action on the tracking error (offset-free MPC, Pannocchia & Rawlings, AIChE J. 2003; as an operator does
// with a joystick): the reference velocity handed to the NMPC and its foothold planner becomes v_cmd + b with
//   ḃ = k_i (v_cmd − v̂) − b / T_leak        (heading frame, planar; v̂ the measured CoM velocity)
// and an anti-windup clamp |b| ≤ min(b_max, b_0 + r |v_cmd|): at the clamp b is rescaled onto it, so it does
// not wind up further outward. The bound grows with the command (r = command_ratio) so that a blocked robot
// does not lurch: pulling a drawer against its end stop, the error stays at the full command for seconds and
// b saturates; when the operator then commands 0, b drops to b_0 at once instead of unwinding through a
// backward walk (measured with a fixed 0.25 m/s bound: 0.17 m backwards at up to 0.16 m/s after the release).
// b_0 (standing_limit) is what the integral may do at a zero command: hold the robot still against a slow
// creep (measured, drawer suite with the arm reaching out, zero command: 0.013 m/s forward, 9 cm over 7 s)
// without undoing the bound above. It shrinks with the command on a ramp-down too. A leak time T_leak > 0
// makes the integral forget (0: none). k_i = 0 turns the feature off (b ≡ 0, the behaviour before it
// existed).
//
// RT class: Update is noexcept, allocation-free, O(1). Not thread-safe.
#pragma once

#include <Eigen/Core>

namespace locomanip::mpc {

struct VelocityIntegralParameters {
  double gain = 1.0;             // k_i (1/s); 0 = off
  double limit = 0.25;           // b_max (m/s)
  double command_ratio = 1.0;    // r: |b| ≤ b_0 + r |v_cmd| as well
  double standing_limit = 0.03;  // b_0 (m/s)
  double leak_time = 0.0;        // T_leak (s); 0 = no leak
};

class VelocityIntegral {
 public:
  explicit VelocityIntegral(const VelocityIntegralParameters& p) noexcept : p_(p) {}

  // Advances b to `time` with the heading-frame command and measurement; returns b. A first call, a step
  // backwards in time, or a gap longer than kMaxGapSeconds (a stalled or restarted loop) only re-arms the
  // clock.
  const Eigen::Vector2d& Update(double time, const Eigen::Vector2d& v_command,
                                const Eigen::Vector2d& v_measured) noexcept;

  const Eigen::Vector2d& correction() const noexcept { return b_; }
  bool enabled() const noexcept { return p_.gain > 0.0; }

  static constexpr double kMaxGapSeconds = 0.1;

 private:
  VelocityIntegralParameters p_;
  Eigen::Vector2d b_ = Eigen::Vector2d::Zero();
  double last_time_ = 0.0;
  bool have_time_ = false;
};

}  // namespace locomanip::mpc
