#include "drivers/teleop/joystick_mapping.hpp"

#include <algorithm>
#include <cmath>

#include "drivers/teleop/deadband.hpp"

namespace locomanip::teleop {

namespace {

using config::ConfigNode;

void ReadAxis(const ConfigNode& axes, const char* key, double max_scale, AxisBinding* b) {
  auto n = axes.Optional(key);
  if (!n) return;
  b->axis = static_cast<int>(n->Required("axis").AsInt(-1, JoystickState::kMaxAxes - 1));
  b->scale = n->Required("scale").AsDouble(-max_scale, max_scale);
  n->CheckNoUnknownKeys();
}

int ReadButton(const ConfigNode& buttons, const char* key, int fallback) {
  return static_cast<int>(buttons.GetInt(key, fallback, -1, JoystickState::kMaxButtons - 1));
}

void ReadJointList(const ConfigNode& root, const char* key, double* out) {
  auto n = root.Optional(key);
  if (!n) return;
  if (!n->IsSequence() || n->yaml().size() != 4)
    n->Fail("value is not a list of 4 numbers", "4 angles in rad");
  const std::vector<ConfigNode> items = n->Items();
  for (int j = 0; j < 4; ++j) out[j] = items[j].AsDouble(-2.0 * M_PI, 2.0 * M_PI);
}

}  // namespace

JoystickMapping JoystickMapping::Load(const std::string& path) {
  return Parse(ConfigNode::LoadFile(path));
}

JoystickMapping JoystickMapping::Parse(const ConfigNode& root) {
  JoystickMapping m;
  m.axis_max = root.GetDouble("axis_max", m.axis_max, 1.0, 1e9);
  m.deadband = root.GetDouble("deadband", m.deadband, 0.0, 0.9);
  if (auto axes = root.Optional("axes")) {
    ReadAxis(*axes, "vx", 2.0, &m.vx);
    ReadAxis(*axes, "vy", 2.0, &m.vy);
    ReadAxis(*axes, "yaw_rate", 3.0, &m.yaw_rate);
    ReadAxis(*axes, "pitch", 0.6, &m.pitch);
    ReadAxis(*axes, "joint_jog", 2.0, &m.joint_jog);
    axes->CheckNoUnknownKeys();
  }
  if (auto buttons = root.Optional("buttons")) {
    m.previous_joint = ReadButton(*buttons, "previous_joint", m.previous_joint);
    m.next_joint = ReadButton(*buttons, "next_joint", m.next_joint);
    m.gripper_close = ReadButton(*buttons, "gripper_close", m.gripper_close);
    m.gripper_open = ReadButton(*buttons, "gripper_open", m.gripper_open);
    m.estop = ReadButton(*buttons, "estop", m.estop);
    buttons->CheckNoUnknownKeys();
  }
  m.gripper_rate = root.GetDouble("gripper_rate", m.gripper_rate, 0.0, 100.0);
  m.height = root.GetDouble("height", m.height, 0.10, 0.50);
  ReadJointList(root, "arm_q_initial", m.arm_q_initial);
  ReadJointList(root, "arm_q_min", m.arm_q_min);
  ReadJointList(root, "arm_q_max", m.arm_q_max);
  for (int j = 0; j < 4; ++j) {
    if (!(m.arm_q_min[j] < m.arm_q_max[j]) || m.arm_q_initial[j] < m.arm_q_min[j] ||
        m.arm_q_initial[j] > m.arm_q_max[j]) {
      const ConfigNode where = root.Has("arm_q_initial") ? root.Required("arm_q_initial") : root;
      where.Fail("joint " + std::to_string(j + 1) + ": initial " + std::to_string(m.arm_q_initial[j]) +
                     " rad, limits [" + std::to_string(m.arm_q_min[j]) + ", " +
                     std::to_string(m.arm_q_max[j]) + "]",
                 "arm_q_min < arm_q_max and arm_q_initial within them");
    }
  }
  root.CheckNoUnknownKeys();
  return m;
}

JoystickTeleop::JoystickTeleop(const JoystickMapping& m) : m_(m) {
  held_.height = m_.height;
  for (int j = 0; j < 4; ++j) held_.arm_q[j] = m_.arm_q_initial[j];
}

double JoystickTeleop::Axis(const JoystickState& js, const AxisBinding& b) const noexcept {
  if (b.axis < 0) return 0.0;
  return b.scale * Deadband(static_cast<double>(js.axis(b.axis)) / m_.axis_max, m_.deadband);
}

uint32_t JoystickTeleop::NewPresses(const JoystickState& js, int button) noexcept {
  if (button < 0) return 0;
  const uint32_t now = js.presses(button);
  const uint32_t n = now - seen_presses_[button];  // unsigned: correct across wrap-around
  seen_presses_[button] = now;
  return n;
}

TeleopCommand JoystickTeleop::Update(const JoystickState& js, double dt) noexcept {
  if (!(dt > 0.0) || dt > 1.0) dt = 0.0;  // first call, a clock jump: do not integrate a jump into the arm
  // Joint selection: every press counts, wrapping around the four joints.
  const int up = static_cast<int>(NewPresses(js, m_.next_joint) % 4);
  const int down = static_cast<int>(NewPresses(js, m_.previous_joint) % 4);
  const int steps = up - down;
  joint_ = ((joint_ + steps) % 4 + 4) % 4;

  const double jog = Axis(js, m_.joint_jog);
  held_.arm_q[joint_] =
      std::clamp(held_.arm_q[joint_] + jog * dt, m_.arm_q_min[joint_], m_.arm_q_max[joint_]);
  // A press sets the gripper's goal (a tap between two cycles is not lost); the target then ramps to it. Open
  // wins over close when both were pressed: releasing an object is the safer of the two.
  if (NewPresses(js, m_.gripper_close) > 0) gripper_goal_ = 1.0;
  if (NewPresses(js, m_.gripper_open) > 0) gripper_goal_ = 0.0;
  const double step = m_.gripper_rate > 0.0 ? m_.gripper_rate * dt : 1.0;
  held_.gripper = std::clamp(gripper_goal_, held_.gripper - step, held_.gripper + step);

  TeleopCommand c = held_;
  c.velocity[0] = Axis(js, m_.vx);
  c.velocity[1] = Axis(js, m_.vy);
  c.yaw_rate = Axis(js, m_.yaw_rate);
  c.pitch = Axis(js, m_.pitch);
  c.estop = NewPresses(js, m_.estop) > 0;
  return c;
}

}  // namespace locomanip::teleop
