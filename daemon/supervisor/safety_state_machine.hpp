// The supervisor's safety state machine. Pure logic (time is passed in), so it is unit-tested exhaustively.
//
//   STARTING ──all processes up──► STANDBY ──arm──► ARMED ──healthy for arm_to_run_s──► RUNNING
//       │                            ▲  ◄──disarm──────┴───────────────────────────────────┘
//       │                            │ clear (cause gone) / rearm_after_fault
//   any critical fault ──► FAULT ──(next tick)──► DAMPING ◄── damp --now, e-stop latch (from any mode)
//                            └─(settle fault while ARMED/RUNNING)─► SETTLING ──settle_ns──► DAMPING
//                                               damp (ARMED/RUNNING) ─┘     └─ a damp fault, e-stop, damp
//                                               --now
//
// FAULT is published for one supervisor cycle so the reason is recorded, then the stack is in DAMPING: Go2
// motors kp = 0 with damping kd, the arm in its safe hold. Settle, then damp (Spot's SETTLE_THEN_CUT): a
// fault that leaves the leg chain working (the process's `fault_response: settle`: estimator, controller, arm
// driver) and a soft `damp` first pass SETTLING, in which the Go2 driver lowers the trunk to its rest pose
// under its own joint PD, for settle_ns; a fault of the chain itself (`fault_response: damp`: the Go2 driver,
// the robot link) damps at once, and so do `damp --now` and the e-stop latch. Leaving DAMPING needs an
// explicit `clear` once the cause is gone, unless the deployment sets rearm_after_fault (refused for
// production deployments).
#pragma once

#include <cstdint>
#include <string>
#include <utility>

#include "ipc/messages/system.hpp"

namespace locomanip::daemon {

struct SafetyOptions {
  bool auto_arm = false;
  int64_t arm_to_run_ns = 200'000'000;
  bool rearm_after_fault = false;
  int64_t settle_ns = 0;  // time in SETTLING before DAMPING; 0: every fault and every damp damps at once
};

// What a fault does to the robot: damp at once, or settle first (only from ARMED or RUNNING, where the legs
// are under control; from any other mode it damps).
enum class FaultResponse : uint8_t { kDamp, kSettle };

struct RequestResult {
  bool accepted;
  std::string message;
};

class SafetyStateMachine {
 public:
  explicit SafetyStateMachine(SafetyOptions options) : options_(options) {}

  ipc::SafetyMode mode() const noexcept { return mode_; }
  const std::string& reason() const noexcept { return reason_; }
  int64_t since_ns() const noexcept { return since_ns_; }
  uint64_t changes() const noexcept { return changes_; }

  // All processes report running for the first time. With an arm blocker set, auto_arm does not arm.
  void OnStartupComplete(int64_t now);
  // A reason arming is refused while the stack is otherwise healthy: a critical preflight finding
  // (daemon/preflight/criticality.hpp). "" = none. Not a fault: nothing damps, only arm is refused.
  void SetArmBlocker(std::string reason) { arm_blocker_ = std::move(reason); }
  const std::string& arm_blocker() const noexcept { return arm_blocker_; }
  // A critical failure (death, hang, stale key channel, startup timeout). Latches until cleared. A damp fault
  // while SETTLING ends the settling at once (DAMPING, both reasons kept).
  void OnFault(int64_t now, const std::string& reason, FaultResponse response = FaultResponse::kDamp);
  // Called every supervisor cycle. `fault_active` says whether some fault cause still exists.
  void OnTick(int64_t now, bool fault_active);
  // Operator requests (arm, disarm, damp, clear). `fault_active` as for OnTick.
  RequestResult OnRequest(int64_t now, ipc::OperatorCommand command, bool fault_active,
                          const std::string& active_fault_text);
  // The stack's e-stop latch is engaged (ipc/estop_latch.hpp): DAMPING with that reason, from any mode but
  // STOPPED; the caller reports the latch as an active fault, so clear and arm are refused while it holds.
  void OnEStop(int64_t now, const std::string& reason);
  // Shutdown.
  void OnStop(int64_t now, const std::string& reason);

 private:
  void Enter(ipc::SafetyMode mode, int64_t now, const std::string& reason);
  bool CanSettle() const noexcept {
    return options_.settle_ns > 0 && (mode_ == ipc::SafetyMode::kArmed || mode_ == ipc::SafetyMode::kRunning);
  }
  SafetyOptions options_;
  bool settle_after_fault_ = false;  // FAULT moves on to SETTLING instead of DAMPING
  ipc::SafetyMode mode_ = ipc::SafetyMode::kStarting;
  std::string reason_ = "starting processes";
  int64_t since_ns_ = 0;
  uint64_t changes_ = 0;
  std::string arm_blocker_;
};

}  // namespace locomanip::daemon
