// The state of a Linux joystick (the joydev API, <linux/joystick.h>, kernel Documentation/input/joydev/
// joystick-api.rst) rebuilt from its js_event stream: the latest value of every axis and button, and a press
// count per button so that a press and release between two teleop cycles is not lost.
//
// JS_EVENT_INIT: on open the driver sends one synthetic event per axis and button, flagged JS_EVENT_INIT,
// giving the state at that instant. They set the state like any event but never count as a press — a button
// held while the device is (re)opened must not select the next arm joint.
#pragma once

#include <linux/joystick.h>

#include <cstdint>

namespace locomanip::teleop {

enum class JsEventStatus : uint8_t {
  kApplied = 0,
  kBadType,    // neither button nor axis (after removing JS_EVENT_INIT)
  kBadNumber,  // axis or button index beyond what is tracked
  kBadValue,   // a button value other than 0 or 1
};

class JoystickState {
 public:
  static constexpr int kMaxAxes = 16;     // a DualShock 4 has 8 on joydev
  static constexpr int kMaxButtons = 32;  // a DualShock 4 has 13 on joydev

  // @realtime. A malformed event changes nothing.
  JsEventStatus Apply(const js_event& e) noexcept;
  // Back to rest (sticks centred, nothing pressed), e.g. when the device is lost. Press counts are kept: they
  // only ever grow, so a consumer's "last seen" count stays valid.
  void Release() noexcept;

  int16_t axis(int i) const noexcept { return i >= 0 && i < kMaxAxes ? axes_[i] : 0; }
  bool button(int i) const noexcept { return i >= 0 && i < kMaxButtons && buttons_[i] != 0; }
  uint32_t presses(int i) const noexcept { return i >= 0 && i < kMaxButtons ? presses_[i] : 0; }
  uint64_t events() const noexcept { return events_; }

 private:
  int16_t axes_[kMaxAxes] = {};
  uint8_t buttons_[kMaxButtons] = {};
  uint32_t presses_[kMaxButtons] = {};
  uint64_t events_ = 0;
};

}  // namespace locomanip::teleop
