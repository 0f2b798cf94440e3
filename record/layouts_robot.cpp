// Field tables of ipc/messages/robot.hpp (message_layout.hpp says how they are checked against the structs).
#include "ipc/messages/robot.hpp"
#include "record/layout_lists.hpp"
#include "record/message_layout.hpp"

namespace locomanip::record {
#define F LOCOMANIP_RECORD_FIELD

LOCOMANIP_RECORD_LAYOUT(ipc::Go2State, F(header), F(tick), F(motor_mode_bits), F(q), F(dq), F(tau_est),
                        F(imu_quat), F(imu_gyro), F(imu_acc), F(imu_rpy), F(foot_force), F(wireless_remote),
                        F(samples_accepted), F(samples_rejected), F(tick_gaps), F(reserved));
LOCOMANIP_RECORD_LAYOUT(ipc::Go2Command, F(header), F(mode), F(source), F(q), F(dq), F(kp), F(kd), F(tau),
                        F(state_stamp_ns), F(estimate_sample_stamp_ns), F(plan_stamp_ns));
LOCOMANIP_RECORD_LAYOUT(ipc::ArmState, F(header), F(q), F(dq), F(tau), F(temperature), F(joint_mode),
                        F(fault), F(finger_position), F(link_phase), F(feedback_missing), F(frames_rejected),
                        F(feedback_mask), F(reserved));
LOCOMANIP_RECORD_LAYOUT(ipc::ArmCommand, F(header), F(mode), F(source), F(tau), F(finger_target),
                        F(reserved));
LOCOMANIP_RECORD_LAYOUT(ipc::SimTruth, F(header), F(sim_time_s), F(base_position), F(base_quat),
                        F(base_linear_velocity), F(base_angular_velocity), F(com_position),
                        F(end_effector_position), F(leg_q), F(arm_q), F(foot_contact_bits),
                        F(body_ground_contact), F(external_force), F(reserved));

#undef F

std::vector<const MessageLayout*> RobotMessageLayouts() {
  static constexpr MessageLayout kGo2State = MakeMessageLayout<ipc::Go2State>();
  static constexpr MessageLayout kGo2Command = MakeMessageLayout<ipc::Go2Command>();
  static constexpr MessageLayout kArmState = MakeMessageLayout<ipc::ArmState>();
  static constexpr MessageLayout kArmCommand = MakeMessageLayout<ipc::ArmCommand>();
  static constexpr MessageLayout kSimTruth = MakeMessageLayout<ipc::SimTruth>();
  return {&kGo2State, &kGo2Command, &kArmState, &kArmCommand, &kSimTruth};
}

}  // namespace locomanip::record
