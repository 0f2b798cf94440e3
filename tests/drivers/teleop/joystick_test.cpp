// The joystick's state and the DualShock 4 mapping, without a device: JS_EVENT_INIT sets state but never
// counts as a press, malformed events are refused, the shipped ds4.yaml maps sticks to velocity / yaw rate /
// pitch through the deadband, the shoulder buttons select the arm joint and the D-pad jogs it within its
// limits, triangle / cross close / open the gripper; the mapping's configuration errors name the key; Update
// does not allocate.
#include <gtest/gtest.h>
#include <linux/joystick.h>

#include <cstdlib>
#include <string>

#include "alloc_guard.hpp"
#include "drivers/teleop/joystick_mapping.hpp"
#include "drivers/teleop/joystick_state.hpp"

namespace locomanip::teleop {
namespace {

js_event Ev(uint8_t type, uint8_t number, int16_t value) {
  js_event e{};
  e.time = 1000;
  e.type = type;
  e.number = number;
  e.value = value;
  return e;
}

JoystickMapping Ds4() {
  return JoystickMapping::Load(std::string(std::getenv("LOCOMANIP_SOURCE_DIR")) + "/config/teleop/ds4.yaml");
}

TEST(TeleopJoystickState, InitEventsSetStateButNeverCountAsPresses) {
  JoystickState js;
  EXPECT_EQ(js.Apply(Ev(JS_EVENT_BUTTON | JS_EVENT_INIT, 5, 1)), JsEventStatus::kApplied);
  EXPECT_EQ(js.Apply(Ev(JS_EVENT_AXIS | JS_EVENT_INIT, 1, -12000)), JsEventStatus::kApplied);
  EXPECT_TRUE(js.button(5));
  EXPECT_EQ(js.axis(1), -12000);
  EXPECT_EQ(js.presses(5), 0u);  // held while the device was opened: not a press
  js.Apply(Ev(JS_EVENT_BUTTON, 5, 0));
  js.Apply(Ev(JS_EVENT_BUTTON, 5, 1));
  EXPECT_EQ(js.presses(5), 1u);
  js.Apply(Ev(JS_EVENT_BUTTON, 5, 1));  // repeated "pressed" without a release: still one press
  EXPECT_EQ(js.presses(5), 1u);
  js.Release();
  EXPECT_FALSE(js.button(5));
  EXPECT_EQ(js.axis(1), 0);
  EXPECT_EQ(js.presses(5), 1u);  // counts survive a release
}

TEST(TeleopJoystickState, MalformedEventsAreRefusedAndChangeNothing) {
  JoystickState js;
  EXPECT_EQ(js.Apply(Ev(0x04, 0, 1)), JsEventStatus::kBadType);
  EXPECT_EQ(js.Apply(Ev(JS_EVENT_AXIS, JoystickState::kMaxAxes, 100)), JsEventStatus::kBadNumber);
  EXPECT_EQ(js.Apply(Ev(JS_EVENT_BUTTON, JoystickState::kMaxButtons, 1)), JsEventStatus::kBadNumber);
  EXPECT_EQ(js.Apply(Ev(JS_EVENT_BUTTON, 3, 7)), JsEventStatus::kBadValue);
  EXPECT_FALSE(js.button(3));
  EXPECT_EQ(js.events(), 0u);
}

TEST(TeleopJoystickMapping, Ds4SticksMapToVelocityYawRateAndPitchThroughTheDeadband) {
  const JoystickMapping m = Ds4();
  JoystickTeleop t(m);
  JoystickState js;
  // At rest: everything zero, height and arm from the mapping.
  TeleopCommand c = t.Update(js, 0.02);
  EXPECT_EQ(c.velocity[0], 0.0);
  EXPECT_EQ(c.yaw_rate, 0.0);
  EXPECT_DOUBLE_EQ(c.height, 0.30);
  EXPECT_DOUBLE_EQ(c.arm_q[1], 3.8);
  // Within the deadband (8 %): nothing.
  js.Apply(Ev(JS_EVENT_AXIS, 1, -2000));  // 6 % up
  EXPECT_EQ(t.Update(js, 0.02).velocity[0], 0.0);
  // Full deflections: left stick up → +0.5 m/s forward, left → +0.3 m/s left, right stick left → +0.8 rad/s,
  // right stick up → +0.25 rad pitch (nose down).
  js.Apply(Ev(JS_EVENT_AXIS, 1, -32767));
  js.Apply(Ev(JS_EVENT_AXIS, 0, -32767));
  js.Apply(Ev(JS_EVENT_AXIS, 3, -32767));
  js.Apply(Ev(JS_EVENT_AXIS, 4, -32767));
  c = t.Update(js, 0.02);
  EXPECT_DOUBLE_EQ(c.velocity[0], 0.5);
  EXPECT_DOUBLE_EQ(c.velocity[1], 0.3);
  EXPECT_DOUBLE_EQ(c.yaw_rate, 0.8);
  EXPECT_DOUBLE_EQ(c.pitch, 0.25);
  // Half-way beyond the deadband: linear in the remaining travel. −32768 (joydev's extreme) clamps to full.
  const int16_t half = static_cast<int16_t>(32767 * (0.08 + 0.92 * 0.5));
  js.Apply(Ev(JS_EVENT_AXIS, 1, half));  // down: backwards
  js.Apply(Ev(JS_EVENT_AXIS, 0, -32768));
  c = t.Update(js, 0.02);
  EXPECT_NEAR(c.velocity[0], -0.25, 1e-4);
  EXPECT_DOUBLE_EQ(c.velocity[1], 0.3);
}

TEST(TeleopJoystickMapping, ShouldersSelectTheJointDpadJogsItWithinLimitsButtonsSetTheGripper) {
  const JoystickMapping m = Ds4();
  JoystickTeleop t(m);
  JoystickState js;
  t.Update(js, 0.02);
  EXPECT_EQ(t.selected_joint(), 0);
  // R1 twice (press + release within one cycle each time): joint 3 (index 2).
  for (int k = 0; k < 2; ++k) {
    js.Apply(Ev(JS_EVENT_BUTTON, 5, 1));
    js.Apply(Ev(JS_EVENT_BUTTON, 5, 0));
  }
  t.Update(js, 0.02);
  EXPECT_EQ(t.selected_joint(), 2);
  // L1 three times: 2 → 1 → 0 → 3 (wraps).
  for (int k = 0; k < 3; ++k) {
    js.Apply(Ev(JS_EVENT_BUTTON, 4, 1));
    js.Apply(Ev(JS_EVENT_BUTTON, 4, 0));
  }
  t.Update(js, 0.02);
  EXPECT_EQ(t.selected_joint(), 3);
  // Back to joint 2 (index 1) and jog it up at 0.3 rad/s for 1 s (50 × 20 ms).
  js.Apply(Ev(JS_EVENT_BUTTON, 4, 1));
  js.Apply(Ev(JS_EVENT_BUTTON, 4, 0));
  js.Apply(Ev(JS_EVENT_BUTTON, 4, 1));
  js.Apply(Ev(JS_EVENT_BUTTON, 4, 0));
  t.Update(js, 0.0);
  ASSERT_EQ(t.selected_joint(), 1);
  js.Apply(Ev(JS_EVENT_AXIS, 7, -32767));  // D-pad up
  TeleopCommand c;
  for (int k = 0; k < 50; ++k) c = t.Update(js, 0.02);
  EXPECT_NEAR(c.arm_q[1], 3.8 + 0.3, 1e-9);
  EXPECT_DOUBLE_EQ(c.arm_q[0], 0.0);  // the others hold
  EXPECT_DOUBLE_EQ(c.arm_q[2], 5.6);
  // Held for long: stops at the joint's upper limit (5.4629 rad).
  for (int k = 0; k < 1000; ++k) c = t.Update(js, 0.02);
  EXPECT_DOUBLE_EQ(c.arm_q[1], 5.4629);
  // Released: holds.
  js.Apply(Ev(JS_EVENT_AXIS, 7, 0));
  c = t.Update(js, 0.02);
  EXPECT_DOUBLE_EQ(c.arm_q[1], 5.4629);
  // Triangle (a tap): the gripper target ramps to closed at 2/s; cross: back to open.
  js.Apply(Ev(JS_EVENT_BUTTON, 2, 1));
  js.Apply(Ev(JS_EVENT_BUTTON, 2, 0));
  c = t.Update(js, 0.1);
  EXPECT_NEAR(c.gripper, 0.2, 1e-12);
  for (int k = 0; k < 10; ++k) c = t.Update(js, 0.1);
  EXPECT_DOUBLE_EQ(c.gripper, 1.0);
  js.Apply(Ev(JS_EVENT_BUTTON, 0, 1));
  for (int k = 0; k < 10; ++k) c = t.Update(js, 0.1);
  EXPECT_DOUBLE_EQ(c.gripper, 0.0);
}

// The PS button (config/teleop/ds4.yaml `estop: 10`): a press, even a tap between two cycles, asks for the
// e-stop once; the next cycles without a new press do not (the latch it engages holds by itself).
TEST(TeleopJoystickMapping, ThePsButtonAsksForTheEStopOncePerPress) {
  JoystickTeleop t(Ds4());
  JoystickState js;
  EXPECT_FALSE(t.Update(js, 0.02).estop);
  js.Apply(Ev(JS_EVENT_BUTTON, 10, 1));
  js.Apply(Ev(JS_EVENT_BUTTON, 10, 0));
  EXPECT_TRUE(t.Update(js, 0.02).estop);
  EXPECT_FALSE(t.Update(js, 0.02).estop);
  js.Apply(Ev(JS_EVENT_BUTTON, 9, 1));  // options: not the e-stop
  EXPECT_FALSE(t.Update(js, 0.02).estop);
}

TEST(TeleopJoystickMapping, ConfigErrorsNameTheKey) {
  const auto error = [](const std::string& yaml) -> std::string {
    try {
      JoystickMapping::Parse(config::ConfigNode::LoadString(yaml, "pad.yaml"));
    } catch (const config::ConfigError& e) {
      return e.what();
    }
    return "(no error)";
  };
  EXPECT_NE(error("axes:\n  vx: {axis: 40, scale: 0.5}\n").find("pad.yaml:2: axes.vx.axis"),
            std::string::npos);
  EXPECT_NE(error("axes:\n  vx: {axis: 1, scale: 5}\n").find("axes.vx.scale"), std::string::npos);
  EXPECT_NE(error("axes:\n  vz: {axis: 1, scale: 1}\n").find("axes.vz: unknown key"), std::string::npos);
  EXPECT_NE(error("deadband: 1.5\n").find("deadband"), std::string::npos);
  EXPECT_NE(error("arm_q_initial: [0, 0, 5.6, 0]\n").find("arm_q_initial"),
            std::string::npos);  // J2 below 0.82
  EXPECT_NE(error("buttons:\n  next_joint: x\n").find("buttons.next_joint"), std::string::npos);
}

TEST(TeleopJoystickMapping, UpdateDoesNotAllocate) {
  JoystickTeleop t(Ds4());
  JoystickState js;
  js.Apply(Ev(JS_EVENT_AXIS, 1, -20000));
  js.Apply(Ev(JS_EVENT_AXIS, 7, -32767));
  double sum = 0;
  test::AllocationGuard guard;
  for (int k = 0; k < 1000; ++k) {
    js.Apply(Ev(JS_EVENT_BUTTON, 5, static_cast<int16_t>(k % 2)));
    sum += t.Update(js, 0.02).velocity[0];
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_GT(sum, 0.0);
}

}  // namespace
}  // namespace locomanip::teleop
