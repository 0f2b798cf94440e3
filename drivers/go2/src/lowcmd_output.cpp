#include "drivers/go2/lowcmd_output.hpp"

#include <algorithm>
#include <cmath>

namespace locomanip::go2 {

void FillDamping(LowCmdImage* cmd, float damping_kd) noexcept {
  for (int i = 0; i < ipc::kLegJoints; ++i) {
    MotorCmdImage& m = cmd->motor_cmd[i];
    m.mode = kMotorModeServo;
    m.q = kPosStopF;
    m.dq = 0.f;
    m.kp = 0.f;
    m.kd = damping_kd;
    m.tau = 0.f;
  }
}

drivers::GateReason LowCmdOutput::Decide(int64_t now_ns, drivers::GateReason supervisor,
                                         ipc::Freshness command_freshness, const ipc::Go2Command& command,
                                         uint32_t foreign_writers, const MotorStateImage* measured,
                                         LowCmdImage* cmd) noexcept {
  using drivers::GateReason;
  GateReason reason = supervisor;
  // Another commander on the domain: neither the controller's command nor our own settle is sent.
  if ((reason == GateReason::kPass || reason == GateReason::kSettle) && foreign_writers > 0)
    reason = GateReason::kForeignCommander;
  if (reason == GateReason::kPass) {
    if (command_freshness != ipc::Freshness::kFresh) {
      reason = GateReason::kCommandStale;
    } else if (command.mode != ipc::LegCommandMode::kActive) {
      reason = GateReason::kCommandSafe;
    }
  }
  for (int i = 0; i < ipc::kLegJoints; ++i) {
    MotorCmdImage& m = cmd->motor_cmd[i];
    m.mode = kMotorModeServo;
    const float limit = kTorqueLimit[i % 3];
    const bool finite = std::isfinite(command.q[i]) && std::isfinite(command.dq[i]) &&
                        std::isfinite(command.kp[i]) && std::isfinite(command.kd[i]) &&
                        std::isfinite(command.tau[i]);
    if (reason == GateReason::kPass && !finite) reason = GateReason::kCommandInvalid;
    if (reason == GateReason::kPass) {
      m.q = command.q[i];
      m.dq = command.dq[i];
      m.kp = std::clamp(command.kp[i], 0.f, kMaxKp);
      m.kd = std::clamp(command.kd[i], 0.f, kMaxKd);
      m.tau = std::clamp(command.tau[i], -limit, limit);
    }
  }
  if (reason == GateReason::kSettle) {
    // From the joint angles measured when SETTLING began; it ends when the supervisor damps.
    if (!settle_.active()) settle_.Start(now_ns, measured);
    settle_.Fill(now_ns, cmd);
  } else {
    settle_.Reset();
  }
  if (reason != GateReason::kPass && reason != GateReason::kSettle) {
    FillDamping(cmd, config_.damping_kd);
    ++damping_cycles_;
  }
  return reason;
}

}  // namespace locomanip::go2
