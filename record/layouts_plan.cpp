// Field tables of ipc/messages/plan.hpp (message_layout.hpp says how they are checked against the structs).
#include "ipc/messages/plan.hpp"
#include "record/layout_lists.hpp"
#include "record/message_layout.hpp"

namespace locomanip::record {
#define F LOCOMANIP_RECORD_FIELD

LOCOMANIP_RECORD_LAYOUT(ipc::NmpcPlan, F(header), F(state_stamp_ns), F(sampling_time), F(horizon), F(status),
                        F(valid), F(iterations), F(solve_ms), F(constraint_violation), F(sequence_of_state),
                        F(contact), F(reserved0), F(x), F(u), F(feet), F(foothold), F(touchdown_time));
LOCOMANIP_RECORD_LAYOUT(ipc::Reference, F(header), F(velocity), F(yaw_rate), F(height), F(pitch), F(arm_q),
                        F(gripper));

#undef F

std::vector<const MessageLayout*> PlanMessageLayouts() {
  static constexpr MessageLayout kNmpcPlan = MakeMessageLayout<ipc::NmpcPlan>();
  static constexpr MessageLayout kReference = MakeMessageLayout<ipc::Reference>();
  return {&kNmpcPlan, &kReference};
}

}  // namespace locomanip::record
