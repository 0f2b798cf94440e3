#include "daemon/supervisor/safety_state_machine.hpp"

namespace locomanip::daemon {

using ipc::SafetyMode;

void SafetyStateMachine::Enter(SafetyMode mode, int64_t now, const std::string& reason) {
  if (mode != mode_) {
    ++changes_;
    since_ns_ = now;
  }
  mode_ = mode;
  reason_ = reason;
}

void SafetyStateMachine::OnStartupComplete(int64_t now) {
  if (mode_ != SafetyMode::kStarting) return;
  if (!arm_blocker_.empty()) {
    Enter(SafetyMode::kStandby, now, "all processes running; arming refused: " + arm_blocker_);
    return;
  }
  Enter(SafetyMode::kStandby, now, "all processes running");
  if (options_.auto_arm) Enter(SafetyMode::kArmed, now, "armed automatically (auto_arm)");
}

void SafetyStateMachine::OnFault(int64_t now, const std::string& reason, FaultResponse response) {
  if (mode_ == SafetyMode::kStopped || mode_ == SafetyMode::kDamping) return;
  // A second fault keeps the first reason (it is the root cause), but a damp fault cuts a settle short.
  if (mode_ == SafetyMode::kFault) {
    if (response == FaultResponse::kDamp) settle_after_fault_ = false;
    return;
  }
  if (mode_ == SafetyMode::kSettling) {
    if (response == FaultResponse::kDamp) Enter(SafetyMode::kDamping, now, reason_ + "; then " + reason);
    return;
  }
  settle_after_fault_ = response == FaultResponse::kSettle && CanSettle();
  Enter(SafetyMode::kFault, now, reason);
}

void SafetyStateMachine::OnTick(int64_t now, bool fault_active) {
  switch (mode_) {
    case SafetyMode::kFault:
      Enter(settle_after_fault_ ? SafetyMode::kSettling : SafetyMode::kDamping, now, reason_);
      settle_after_fault_ = false;
      break;
    case SafetyMode::kSettling:
      if (now - since_ns_ >= options_.settle_ns) Enter(SafetyMode::kDamping, now, reason_);
      break;
    case SafetyMode::kDamping:
      if (options_.rearm_after_fault && !fault_active) {
        Enter(SafetyMode::kStandby, now, "fault cleared automatically (rearm_after_fault): " + reason_);
        if (options_.auto_arm && arm_blocker_.empty())
          Enter(SafetyMode::kArmed, now, "re-armed automatically (auto_arm)");
      }
      break;
    case SafetyMode::kArmed:
      if (!fault_active && now - since_ns_ >= options_.arm_to_run_ns)
        Enter(SafetyMode::kRunning, now, "controllers engaged");
      break;
    default:
      break;
  }
}

RequestResult SafetyStateMachine::OnRequest(int64_t now, ipc::OperatorCommand command, bool fault_active,
                                            const std::string& active_fault_text) {
  const std::string from = ipc::ToString(mode_);
  switch (command) {
    case ipc::OperatorCommand::kStatus:
      return {true, "mode " + from + ": " + reason_};
    case ipc::OperatorCommand::kDamp:
      if (mode_ == SafetyMode::kStopped) return {false, "the stack is stopping"};
      if (mode_ == SafetyMode::kSettling) return {true, "already settling, then damping"};
      if (CanSettle()) {
        Enter(SafetyMode::kSettling, now, "operator stop (locomanip damp): settling, then damping");
        return {true, "settling, then damping (locomanip damp --now damps at once)"};
      }
      Enter(SafetyMode::kDamping, now, "operator e-stop (locomanip damp)");
      return {true, "damping now"};
    case ipc::OperatorCommand::kDampNow:
      if (mode_ == SafetyMode::kStopped) return {false, "the stack is stopping"};
      Enter(SafetyMode::kDamping, now, "operator e-stop (locomanip damp --now)");
      return {true, "damping now"};
    case ipc::OperatorCommand::kArm:
      if (mode_ == SafetyMode::kArmed || mode_ == SafetyMode::kRunning) return {true, "already " + from};
      if (mode_ == SafetyMode::kSettling)
        return {false,
                "cannot arm from SETTLING (it ends in DAMPING; then clear the fault: " + reason_ + ")"};
      if (mode_ != SafetyMode::kStandby)
        return {false, "cannot arm from " + from + (mode_ == SafetyMode::kDamping || mode_ == SafetyMode::kFault
                                                        ? " (clear the fault first: " + reason_ + ")"
                                                        : " (wait for STANDBY)")};
      if (fault_active) return {false, "cannot arm: " + active_fault_text};
      if (!arm_blocker_.empty()) return {false, "cannot arm: " + arm_blocker_};
      Enter(SafetyMode::kArmed, now, "armed by operator");
      return {true, "armed"};
    case ipc::OperatorCommand::kDisarm:
      if (mode_ == SafetyMode::kStandby) return {true, "already STANDBY"};
      if (mode_ != SafetyMode::kArmed && mode_ != SafetyMode::kRunning)
        return {false, "cannot disarm from " + from + " (use clear to leave " + from + ")"};
      Enter(SafetyMode::kStandby, now, "disarmed by operator");
      return {true, "disarmed"};
    case ipc::OperatorCommand::kClear:
      if (mode_ == SafetyMode::kSettling) return {false, "settling: clear once it is DAMPING"};
      if (mode_ != SafetyMode::kDamping && mode_ != SafetyMode::kFault) return {false, "no fault to clear (" + from + ")"};
      if (fault_active) return {false, "fault cause still present: " + active_fault_text};
      Enter(SafetyMode::kStandby, now, "fault cleared by operator (was: " + reason_ + ")");
      return {true, "cleared"};
  }
  return {false, "unknown request"};
}

void SafetyStateMachine::OnEStop(int64_t now, const std::string& reason) {
  if (mode_ == SafetyMode::kStopped || mode_ == SafetyMode::kDamping) return;
  Enter(SafetyMode::kDamping, now, reason);
}

void SafetyStateMachine::OnStop(int64_t now, const std::string& reason) { Enter(SafetyMode::kStopped, now, reason); }

}  // namespace locomanip::daemon
