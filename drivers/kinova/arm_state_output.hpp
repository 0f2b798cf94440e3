// The driver's "arm.state" message from the CAN master's view of the arm: joint feedback, fingers, link
// phase, counters and which joints have ever answered (ipc::ArmState::feedback_mask). A joint that never
// answered keeps q = dq = tau = 0 with its bit clear, so no consumer mistakes the default for a measurement.
//
// RT class: noexcept, allocation-free.
#pragma once

#include "drivers/kinova/arm_master.hpp"
#include "ipc/messages/robot.hpp"

namespace locomanip::kinova {

void FillArmState(const ArmCanMaster& master, ipc::ArmState* state) noexcept;

}  // namespace locomanip::kinova
