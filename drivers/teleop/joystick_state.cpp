#include "drivers/teleop/joystick_state.hpp"

namespace locomanip::teleop {

JsEventStatus JoystickState::Apply(const js_event& e) noexcept {
  const bool init = (e.type & JS_EVENT_INIT) != 0;
  const uint8_t type = e.type & static_cast<uint8_t>(~JS_EVENT_INIT);
  if (type == JS_EVENT_AXIS) {
    if (e.number >= kMaxAxes) return JsEventStatus::kBadNumber;
    axes_[e.number] = e.value;
  } else if (type == JS_EVENT_BUTTON) {
    if (e.number >= kMaxButtons) return JsEventStatus::kBadNumber;
    if (e.value != 0 && e.value != 1) return JsEventStatus::kBadValue;
    if (e.value == 1 && buttons_[e.number] == 0 && !init) ++presses_[e.number];
    buttons_[e.number] = static_cast<uint8_t>(e.value);
  } else {
    return JsEventStatus::kBadType;
  }
  ++events_;
  return JsEventStatus::kApplied;
}

void JoystickState::Release() noexcept {
  for (auto& a : axes_) a = 0;
  for (auto& b : buttons_) b = 0;
}

}  // namespace locomanip::teleop
