// The Go2 driver's own settle, the first half of "settle, then damp" (SafetyMode::kSettling,
// daemon/supervisor/safety_state_machine.hpp): when a fault leaves the leg chain working (the estimator, the
// controller or the arm driver lost, or a soft `locomanip damp`), the legs are lowered under the driver's own
// joint PD before the supervisor damps them, so the robot sits down instead of collapsing with the arm on its
// back.
//
// From the joint angles measured when the settle starts, each motor's target follows a smoothstep
// s(x) = 3x² − 2x³ (zero velocity at both ends) to the rest pose over duration_s, with its derivative as the
// velocity target, and then holds the rest pose. No feed-forward: it needs nothing but the joint encoders (no
// estimator, no model), and PD sag under the robot's weight only lowers it further towards where it is going.
// Boston Dynamics' Spot does the same with its SETTLE_THEN_CUT e-stop level. @realtime: no allocation.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>

#include "drivers/go2/constants.hpp"
#include "drivers/go2/image.hpp"

namespace locomanip::go2 {

struct SettleConfig {
  // The SDK2 crouch target (go2.md §3.5; wbc/stand StandConfig::q_lie): legs folded, trunk about 0.13 m high.
  std::array<float, kLegMotors> q_rest = {0, 1.36f, -2.65f, 0, 1.36f, -2.65f,
                                          0, 1.36f, -2.65f, 0, 1.36f, -2.65f};
  double duration_s = 1.0;
  float kp = 80;  // N·m/rad: the stand controller's gain (wbc/stand)
  float kd = 4;   // N·m/(rad/s)
};

class SettleMotion {
 public:
  explicit SettleMotion(const SettleConfig& config) : config_(config) {}

  // Begins at `now_ns` from the measured joint angles (motor order, rad).
  void Start(int64_t now_ns, const MotorStateImage* measured) noexcept {
    start_ns_ = now_ns;
    for (std::size_t i = 0; i < kLegMotors; ++i) from_[i] = measured[i].q;
    active_ = true;
  }
  void Reset() noexcept { active_ = false; }
  bool active() const noexcept { return active_; }
  // 0 at the start, 1 once the rest pose is reached (and held).
  double progress(int64_t now_ns) const noexcept {
    const double x = static_cast<double>(now_ns - start_ns_) * 1e-9 / config_.duration_s;
    return std::clamp(x, 0.0, 1.0);
  }

  // The settle command of `now_ns` into the 12 leg motors of `cmd` (servo mode, PD targets, no torque).
  void Fill(int64_t now_ns, LowCmdImage* cmd) const noexcept {
    const double x = progress(now_ns);
    const double s = x * x * (3 - 2 * x);
    const double ds = x < 1 ? 6 * x * (1 - x) / config_.duration_s : 0.0;  // d s / d t
    for (std::size_t i = 0; i < kLegMotors; ++i) {
      MotorCmdImage& m = cmd->motor_cmd[i];
      const double delta = static_cast<double>(config_.q_rest[i]) - from_[i];
      m.mode = kMotorModeServo;
      m.q = static_cast<float>(from_[i] + s * delta);
      m.dq = static_cast<float>(ds * delta);
      m.tau = 0;
      m.kp = config_.kp;
      m.kd = config_.kd;
    }
  }

 private:
  SettleConfig config_;
  std::array<double, kLegMotors> from_{};
  int64_t start_ns_ = 0;
  bool active_ = false;
};

}  // namespace locomanip::go2
