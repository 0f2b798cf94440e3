// Messages between the drivers, the estimator and the controllers. Joint arrays of the legs are in Unitree SDK
// motor order FR_0, FR_1, FR_2, FL_0, …, RL_2 (hip, thigh, calf per leg), which is also the order of the robot
// model's leg joints (model/ordering.hpp). Units SI: rad, rad/s, N·m, m/s². Layouts fixed: change → bump kVersion.
#pragma once

#include <cstdint>

#include "ipc/message.hpp"

namespace locomanip::ipc {

inline constexpr int kLegJoints = 12;
inline constexpr int kArmJoints = 4;
inline constexpr int kFingers = 3;

// Written by the Go2 driver on "go2.state" from every accepted rt/lowstate sample.
struct Go2State {
  static constexpr char kTypeName[] = "locomanip.Go2State";
  static constexpr uint32_t kVersion = 1;
  MsgHeader header;
  uint32_t tick;               // LowState.tick (ms on the robot and in the simulator)
  uint32_t motor_mode_bits;    // bit i: motor i reports servo mode
  float q[kLegJoints];
  float dq[kLegJoints];
  float tau_est[kLegJoints];
  float imu_quat[4];           // w, x, y, z (body → world)
  float imu_gyro[3];           // rad/s, body frame
  float imu_acc[3];            // m/s², body frame, includes gravity
  float imu_rpy[3];
  int16_t foot_force[4];
  uint8_t wireless_remote[40]; // the Go2 remote's bytes, passed through for teleoperation
  uint32_t samples_accepted;   // driver counters, for health and logs
  uint32_t samples_rejected;
  uint32_t tick_gaps;
  uint32_t reserved[2];  // explicit tail padding to a multiple of 8
};
static_assert(sizeof(Go2State) == 32 + 8 + 3 * 48 + 16 + 36 + 8 + 40 + 20);

enum class LegCommandMode : uint32_t {
  kDamping = 0,  // the driver sends kp = 0, kd = damping_kd, tau = 0 whatever the fields say
  kActive = 1,   // the driver sends the fields (clamped to limits)
};

// Written by the leg controller (stand controller or WBC) on "go2.command"; the driver turns it into
// rt/lowcmd: tau + kp (q − q_meas) + kd (dq − dq_meas) per motor.
//
// v2: the stamps of what the command answers, so the Go2 driver can measure the LowState → LowCmd latency
// through the chain (driver → estimator → controller → driver; `locomanip bench rt`). 0 = not known.
struct Go2Command {
  static constexpr char kTypeName[] = "locomanip.Go2Command";
  static constexpr uint32_t kVersion = 2;
  MsgHeader header;
  LegCommandMode mode;
  uint32_t source;  // which controller wrote it (1 stand, 2 wbc, 3 hold stance), for logs
  float q[kLegJoints];
  float dq[kLegJoints];
  float kp[kLegJoints];
  float kd[kLegJoints];
  float tau[kLegJoints];
  int64_t state_stamp_ns;            // header.stamp_ns of the go2.state the controller read (joint feedback)
  int64_t estimate_sample_stamp_ns;  // the go2.state its base estimate was computed from (BaseEstimate)
  int64_t plan_stamp_ns;  // state_stamp_ns of the NMPC plan it tracked (its age at use: now − this)
};
static_assert(sizeof(Go2Command) == 32 + 8 + 5 * 48 + 3 * 8);

// Written by the Kinova driver on "arm.state" from the actuators' feedback frames.
struct ArmState {
  static constexpr char kTypeName[] = "locomanip.ArmState";
  static constexpr uint32_t kVersion = 2;  // 2: feedback_mask
  MsgHeader header;
  float q[kArmJoints];
  float dq[kArmJoints];
  float tau[kArmJoints];
  float temperature[kArmJoints];
  uint32_t joint_mode[kArmJoints];  // kinova::JointMode
  uint32_t fault[kArmJoints];       // kinova::ErrorCode, 0 = none
  float finger_position[kFingers];
  uint32_t link_phase;              // kinova::MasterPhase
  uint32_t feedback_missing;        // counters
  uint32_t frames_rejected;
  // Bit j set: joint j has delivered feedback since the driver started. Until every bit is set, q, dq and tau of
  // the silent joints are the driver's zero defaults, not measurements (ArmStateMeasured). On the wall clock
  // the arm may come up a second after the driver (its torque-mode entry is retried every second), and a
  // controller that planned from q = 0 in that time started 2.5 rad away from the real arm.
  uint32_t feedback_mask;
  uint32_t reserved;  // explicit tail padding to a multiple of 8
};
static_assert(sizeof(ArmState) == 32 + 6 * 16 + 12 + 20);

inline constexpr uint32_t kArmFeedbackComplete = (1u << kArmJoints) - 1u;
// Whether `s` measures every joint (every consumer checks this besides freshness).
constexpr bool ArmStateMeasured(const ArmState& s) noexcept {
  return (s.feedback_mask & kArmFeedbackComplete) == kArmFeedbackComplete;
}

enum class ArmCommandMode : uint32_t {
  kHold = 0,    // the actuators hold position (the arm's safe mode)
  kTorque = 1,  // apply tau
};

// Written by the controller that owns the arm (WBC passing the NMPC's torques, or the stand controller holding).
struct ArmCommand {
  static constexpr char kTypeName[] = "locomanip.ArmCommand";
  static constexpr uint32_t kVersion = 1;
  MsgHeader header;
  ArmCommandMode mode;
  uint32_t source;
  float tau[kArmJoints];
  float finger_target[kFingers];  // finger positions; NaN = no change
  uint32_t reserved;
};
static_assert(sizeof(ArmCommand) == 32 + 8 + 16 + 16);

// Ground truth from the simulator on "sim.truth", for evaluation and estimator error only: no controller reads it.
struct SimTruth {
  static constexpr char kTypeName[] = "locomanip.SimTruth";
  static constexpr uint32_t kVersion = 1;
  MsgHeader header;
  double sim_time_s;
  double base_position[3];       // trunk origin, world
  double base_quat[4];           // w, x, y, z
  double base_linear_velocity[3];   // world frame
  double base_angular_velocity[3];  // body frame
  double com_position[3];        // whole robot, world
  double end_effector_position[3];
  double leg_q[kLegJoints];
  double arm_q[kArmJoints];
  uint32_t foot_contact_bits;    // bit i: foot i (FR, FL, RR, RL) touches the ground
  uint32_t body_ground_contact;  // 1 if the trunk or an arm link touched the ground (a fall)
  double external_force[3];      // push currently applied, world
  double reserved[2];
};
static_assert(sizeof(SimTruth) == 32 + 8 + 24 + 32 + 24 * 4 + 96 + 32 + 8 + 24 + 16);

}  // namespace locomanip::ipc
