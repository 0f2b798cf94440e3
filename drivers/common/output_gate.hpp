// The drivers' last safety layer: whether actuator commands from the controllers may pass, or the driver
// sends its own safe command (Go2: damping; arm: hold). Commands pass only when
//   - the supervisor's status is fresh (its heartbeat channel younger than supervisor_timeout) and its
//     mode is ARMED or RUNNING, and
//   - the controller's command is fresh (younger than command_timeout) and asks for active control.
// Anything else — a stale or absent supervisor, FAULT, DAMPING, STANDBY, a dead or late controller — gives
// the safe command; SETTLING (kSettle) gives the Go2 driver's settle (drivers/go2/settle_motion.hpp) and the
// arm its hold. Both checks run on the process's own clock (wall or lockstep) every cycle. @realtime.
#pragma once

#include <cstdint>

#include "ipc/estop_latch.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/messages/system.hpp"

namespace locomanip::drivers {

enum class GateReason : uint32_t {
  kPass = 0,
  kSupervisorStale = 1,
  kNotArmed = 2,
  kCommandStale = 3,
  kCommandSafe = 4,  // the controller itself asks for the safe mode
  kCommandInvalid = 5,
  kEStop = 6,             // the e-stop latch is engaged (locomanip damp, a joystick or remote button)
  kForeignCommander = 7,  // Go2: another writer of rt/lowcmd is on the domain (foreign_writer_watch.hpp)
  kSettle = 8,            // the supervisor is SETTLING: the Go2 driver lowers the legs itself, the arm holds
};
inline const char* ToString(GateReason r) noexcept {
  switch (r) {
    case GateReason::kPass: return "pass";
    case GateReason::kSupervisorStale: return "supervisor-stale";
    case GateReason::kNotArmed: return "not-armed";
    case GateReason::kCommandStale: return "command-stale";
    case GateReason::kCommandSafe: return "command-safe";
    case GateReason::kCommandInvalid: return "command-invalid";
    case GateReason::kEStop:
      return "e-stop";
    case GateReason::kForeignCommander:
      return "foreign-commander";
    case GateReason::kSettle:
      return "settle";
  }
  return "?";
}

class SupervisorGate {
 public:
  SupervisorGate(const std::string& stack, int64_t supervisor_timeout_ns)
      : status_(stack, "supervisor.status"), estop_(stack), timeout_ns_(supervisor_timeout_ns) {}

  // Reads the e-stop latch and the supervisor's status; kPass when released, armed and fresh. `age_ns` gets
  // the status age (-1 if none).
  GateReason Check(int64_t now_ns, int64_t* age_ns, ipc::Freshness* freshness) noexcept {
    ipc::SupervisorStatus s;
    const ipc::Freshness f = status_.Check(now_ns, timeout_ns_, &s);
    if (freshness) *freshness = f;
    if (age_ns) *age_ns = f == ipc::Freshness::kNoData ? -1 : now_ns - s.header.stamp_ns;
    if (estop_.engaged()) return GateReason::kEStop;
    if (f != ipc::Freshness::kFresh) return GateReason::kSupervisorStale;
    mode_ = s.mode;
    if (s.mode == ipc::SafetyMode::kSettling) return GateReason::kSettle;
    if (s.mode != ipc::SafetyMode::kArmed && s.mode != ipc::SafetyMode::kRunning) return GateReason::kNotArmed;
    return GateReason::kPass;
  }
  ipc::SafetyMode last_mode() const noexcept { return mode_; }

 private:
  ipc::LatestReader<ipc::SupervisorStatus> status_;
  ipc::EStopLatch estop_;
  int64_t timeout_ns_;
  ipc::SafetyMode mode_ = ipc::SafetyMode::kStarting;
};

}  // namespace locomanip::drivers
