#include "wbc/whole_body/wbc_mode_machine.hpp"

#include <stdexcept>
#include <string>

namespace locomanip::wbc {

const char* ToString(WbcMode m) noexcept {
  switch (m) {
    case WbcMode::kWaiting:
      return "waiting";
    case WbcMode::kStandingUp:
      return "standing-up";
    case WbcMode::kTracking:
      return "tracking";
    case WbcMode::kPlanHold:
      return "plan-hold";
    case WbcMode::kSettling:
      return "settling";
    case WbcMode::kSafeStance:
      return "safe-stance";
    case WbcMode::kDamping:
      return "damping";
  }
  return "?";
}

void WbcModeMachine::Configure(const WbcModeConfig& config) {
  if (config.max_qp_failures < 1) {
    throw std::invalid_argument("WbcModeConfig::max_qp_failures must be >= 1, got " +
                                std::to_string(config.max_qp_failures));
  }
  config_ = config;
  configured_ = true;
}

void WbcModeMachine::Activate() noexcept {
  active_ = configured_;
  mode_ = WbcMode::kWaiting;
  qp_failures_in_row_ = 0;
}

void WbcModeMachine::Deactivate() noexcept {
  active_ = false;
  mode_ = WbcMode::kWaiting;
}

void WbcModeMachine::EnterSafeStance(WbcModeActions* a) noexcept {
  if (mode_ != WbcMode::kSafeStance) ++counters_.safe_stance_entries;
  mode_ = WbcMode::kSafeStance;
  a->start_stand_up = true;  // from wherever the legs are to the nominal stance
  a->reset_swing = true;
}

void WbcModeMachine::EnterSettling(WbcModeActions* a) noexcept {
  mode_ = WbcMode::kSettling;
  a->start_settle = true;
  ++counters_.settle_entries;
}

WbcModeActions WbcModeMachine::Update(const WbcModeInputs& in) noexcept {
  WbcModeActions a;
  settle_at_rest_ = in.settle_at_rest;
  if (!active_) {
    mode_ = WbcMode::kWaiting;
    return a;
  }
  if (!in.state_fresh) {  // no trustworthy joint state: damping; the stand-up starts again when it returns
    mode_ = WbcMode::kDamping;
    return a;
  }
  if (!in.armed) {
    a.reset_stand = a.reset_swing = true;
    mode_ = WbcMode::kWaiting;
  } else if (mode_ == WbcMode::kWaiting || mode_ == WbcMode::kDamping) {
    a.start_stand_up = true;
    mode_ = WbcMode::kStandingUp;
  }
  // A stand-up started this cycle has not reached its stance, whatever the controller said before.
  const bool stance_reached = in.stance_reached && !a.start_stand_up;
  const bool can_track = in.plan_fresh && in.estimate_ok && in.arm_fresh;
  const bool plans_back = mode_ == WbcMode::kStandingUp || in.plan_steady;  // after a loss, steady plans
  if ((mode_ == WbcMode::kStandingUp || mode_ == WbcMode::kSafeStance) && stance_reached && can_track &&
      plans_back) {
    mode_ = WbcMode::kTracking;
    a.reset_swing = true;
    qp_failures_in_row_ = 0;
  }
  if (mode_ == WbcMode::kSettling) {
    if (!in.estimate_ok || !in.arm_fresh) {
      EnterSafeStance(&a);
    } else if (in.settle_complete && in.plan_fresh && in.plan_steady && qp_failures_in_row_ == 0) {
      mode_ = WbcMode::kTracking;  // the swing planner goes on from the feet where they are
    }
  }
  if (mode_ == WbcMode::kTracking || mode_ == WbcMode::kPlanHold) {
    if (!in.estimate_ok || !in.arm_fresh) {
      EnterSafeStance(&a);
    } else if (!in.plan_usable) {
      EnterSettling(&a);
    } else {
      mode_ = in.plan_fresh ? WbcMode::kTracking : WbcMode::kPlanHold;
      if (mode_ == WbcMode::kPlanHold) ++counters_.plan_hold_cycles;
    }
  }
  return a;
}

WbcModeActions WbcModeMachine::ReportQp(bool optimal) noexcept {
  WbcModeActions a;
  if (!QpInCharge(mode_)) return a;
  if (optimal) {
    qp_failures_in_row_ = 0;
    return a;
  }
  ++counters_.qp_failures;
  const bool too_many = ++qp_failures_in_row_ >= config_.max_qp_failures;
  if (mode_ == WbcMode::kSettling) {
    a.qp_fallback = true;
    ++counters_.fallback_cycles;
    // With a foot in the air or the trunk still moving the stand controller would take the robot
    // mid-stride; settled, it is the safe stance it was made for.
    if (too_many && settle_at_rest_) EnterSafeStance(&a);
  } else if (too_many) {
    EnterSettling(&a);
  }
  return a;
}

}  // namespace locomanip::wbc
