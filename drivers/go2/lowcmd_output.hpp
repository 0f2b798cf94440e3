// What the Go2 driver sends to the motors each cycle (step 2 of driver_main.cpp), without the process around
// it: from the supervisor gate's verdict (drivers/common/output_gate.hpp), the controller's go2.command and
// its freshness, and the number of other rt/lowcmd writers on the domain, the LowCmd image and the reason for
// it:
//   pass              the controller's command, every value finite, kp/kd/tau clamped to the motors' limits;
//   settle            the supervisor is SETTLING: the driver's own settle from the joint angles measured when
//   it
//                     began (settle_motion.hpp);
//   anything else     the driver's damping (no position reference, kp = 0, kd = damping_kd): not armed, a
//   stale
//                     supervisor, the e-stop latch, a stale, safe-mode or non-finite command, or another
//                     commander on the domain (which overrides pass and settle alike: nothing of ours is sent
//                     beside it).
// driver_main.cpp is the glue; tests/drivers/go2/lowcmd_output_test.cpp drives this directly.
//
// RT class: Decide is noexcept and allocation-free.
#pragma once

#include <cstdint>

#include "drivers/common/output_gate.hpp"
#include "drivers/go2/image.hpp"
#include "drivers/go2/settle_motion.hpp"
#include "ipc/messages/robot.hpp"

namespace locomanip::go2 {

// Motor torque limits (go2.md §3.2: hip and thigh 23.7 N·m, calf 45.43 N·m since URDF commit 79f054e).
inline constexpr float kTorqueLimit[3] = {23.7f, 23.7f, 45.43f};
inline constexpr float kMaxKp = 300.f;  // N·m/rad: above any gain the controllers use (Unitree's Gazebo: 300)
inline constexpr float kMaxKd = 20.f;

// The driver's own safe command: no position reference (PosStopF), zero velocity reference, kp = 0, damping
// kd.
void FillDamping(LowCmdImage* cmd, float damping_kd) noexcept;

struct LowCmdOutputConfig {
  float damping_kd = 2.0f;
  SettleConfig settle;
};

class LowCmdOutput {
 public:
  explicit LowCmdOutput(const LowCmdOutputConfig& config) : config_(config), settle_(config.settle) {}

  // This cycle's command into *cmd; returns the reason it is what it is. `measured`: the newest LowState's
  // motors (the settle starts from them). @realtime
  drivers::GateReason Decide(int64_t now_ns, drivers::GateReason supervisor, ipc::Freshness command_freshness,
                             const ipc::Go2Command& command, uint32_t foreign_writers,
                             const MotorStateImage* measured, LowCmdImage* cmd) noexcept;

  uint64_t damping_cycles() const noexcept { return damping_cycles_; }

 private:
  LowCmdOutputConfig config_;
  SettleMotion settle_;
  uint64_t damping_cycles_ = 0;
};

}  // namespace locomanip::go2
