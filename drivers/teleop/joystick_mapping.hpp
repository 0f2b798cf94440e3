// Gamepad → TeleopCommand, the DualShock 4 mapping of the paper (config/teleop/ds4.yaml): left stick base vx
// / vy, right stick x yaw rate, right stick y pitch, shoulder buttons select the arm joint to jog, D-pad
// up/down jogs it, triangle / cross set the gripper's goal to closed / open. Which joydev axis and button
// does what, the scales and the deadband are all in the YAML, so another pad is a new file, not new code.
//
// Velocity, yaw rate and pitch follow the sticks (absolute: centred stick = zero); the arm joints and the
// gripper are integrated (the jog is a rate while held; the gripper target ramps to the goal its last press
// set) and hold their value otherwise, within the configured joint limits.
#pragma once

#include <cmath>
#include <string>

#include "config/loader/config_node.hpp"
#include "drivers/teleop/joystick_state.hpp"
#include "drivers/teleop/teleop_command.hpp"

namespace locomanip::teleop {

struct AxisBinding {
  int axis = -1;  // joydev axis index, -1: unbound
  double scale =
      0.0;  // output per unit of normalised deflection (after the deadband); its sign sets direction
};

struct JoystickMapping {
  double axis_max = 32767.0;                 // joydev reports axes in [-32767, 32767]
  double deadband = 0.08;                    // fraction of full travel
  AxisBinding vx, vy, yaw_rate, pitch;       // m/s, m/s, rad/s, rad
  AxisBinding joint_jog;                     // rad/s of the selected arm joint
  int previous_joint = -1, next_joint = -1;  // buttons, -1: unbound
  int gripper_close = -1, gripper_open = -1;
  int estop =
      -1;  // a press engages the stack's e-stop latch (ipc/estop_latch.hpp); only `locomanip clear` releases
  double gripper_rate = 2.0;  // 1/s: how fast the gripper target moves to the goal a press set (0: at once)
  double height = 0.30;       // m, constant (the pad has no axis left for it)
  double arm_q_initial[4] = {0.0, 3.8, 5.6, 0.0};
  double arm_q_min[4] = {-M_PI, 0.8203, 0.3316, -M_PI};
  double arm_q_max[4] = {M_PI, 5.4629, 5.9516, M_PI};

  // Set-up: throws config::ConfigError (file, line, key path, value, expectation).
  static JoystickMapping Load(const std::string& path);
  static JoystickMapping Parse(const config::ConfigNode& root);
};

class JoystickTeleop {
 public:
  explicit JoystickTeleop(const JoystickMapping& m);

  // The command for the current joystick state, `dt` s after the previous call (integrates the jogs).
  // @realtime: noexcept, no allocation.
  TeleopCommand Update(const JoystickState& js, double dt) noexcept;

  int selected_joint() const noexcept { return joint_; }

 private:
  double Axis(const JoystickState& js, const AxisBinding& b) const noexcept;
  uint32_t NewPresses(const JoystickState& js, int button) noexcept;

  JoystickMapping m_;
  TeleopCommand held_;  // arm and gripper targets (integrated), height
  int joint_ = 0;
  double gripper_goal_ = 0.0;
  uint32_t seen_presses_[JoystickState::kMaxButtons] = {};
};

}  // namespace locomanip::teleop
