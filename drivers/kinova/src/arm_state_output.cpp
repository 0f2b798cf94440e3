#include "drivers/kinova/arm_state_output.hpp"

namespace locomanip::kinova {

void FillArmState(const ArmCanMaster& master, ipc::ArmState* state) noexcept {
  uint32_t mask = 0;
  for (int j = 0; j < kNumJoints; ++j) {
    const JointState& js = master.joint(j);
    state->q[j] = static_cast<float>(js.q);
    state->dq[j] = static_cast<float>(js.dq);
    state->tau[j] = static_cast<float>(js.tau);
    state->temperature[j] = static_cast<float>(js.temperature);
    state->joint_mode[j] = static_cast<uint32_t>(js.mode);
    state->fault[j] = static_cast<uint32_t>(js.fault);
    if (js.feedback_count > 0) mask |= 1u << j;
  }
  for (int f = 0; f < kNumFingers; ++f) state->finger_position[f] = static_cast<float>(master.finger(f).q);
  const MasterCounters& mc = master.counters();
  state->link_phase = static_cast<uint32_t>(master.phase());
  state->feedback_missing = static_cast<uint32_t>(mc.feedback_missing);
  state->frames_rejected = static_cast<uint32_t>(mc.frames_rejected);
  state->feedback_mask = mask;
}

}  // namespace locomanip::kinova
