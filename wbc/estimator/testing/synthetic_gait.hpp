// Synthetic walking data for the estimator's tests and benchmark, generated from the robot model itself: a
// known trunk trajectory (speed ramp, constant turn rate, vertical bob, roll/pitch sway), a trot schedule,
// stance feet rolling without slipping (as the simulator's sphere feet do; or fixed) plus a random slide per
// stance, encoder offsets, swing feet on smooth arcs to Raibert-style touchdown points, joint angles by
// numerical leg IK on the model's FK, joint rates by central differences, and IMU readings synthesised from
// the trajectory:
//   quat = R_WT exp(δθ),   gyro = ω_T + n,   acc = R_WTᵀ (a + ω̇_W × r + ω_W × (ω_W × r) − g) + b + n,
// with r = R_WT p_TImu_T the IMU lever arm (both terms, so the estimator's neglect of ω̇×r is exercised). All
// noise comes from one seeded generator. Setup-time code: allocates freely, never used in a controller.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

#include "ipc/messages/robot.hpp"
#include "locomanip/model/multibody.hpp"
#include "wbc/estimator/base_estimator.hpp"

namespace locomanip::wbc::testing {

struct GaitConfig {
  double duration_s = 10.0;
  double dt = 0.002;  // sample period (500 Hz, the WBC rate)
  // Trunk motion: forward / lateral speed (yaw frame) and yaw rate reached after ramp_s (smoothstep ramp).
  double forward_speed = 0.5;
  double lateral_speed = 0.0;
  double yaw_rate = 0.1;
  double ramp_s = 1.0;
  double body_height = 0.28;        // trunk origin above the ground, m
  double height_amplitude = 0.005;  // vertical bob at twice the gait frequency, m
  double roll_amplitude = 0.03;     // sway at the gait frequency, rad
  double pitch_amplitude = 0.02;
  // Trot: diagonal pairs (FR, RL) and (FL, RR) half a period apart; duty = stance fraction (≥ 1: stand
  // still).
  double gait_period = 0.5;
  double duty = 0.6;
  double swing_height = 0.08;
  double ground_height = 0.0;
  double ground_slope = 0.0;  // ground z = ground_height + ground_slope · x (world); rolling still about e_z
  double foot_radius = 0.022;  // sphere feet; the state and FK use the centres
  bool rolling_feet = true;    // stance feet roll without slipping (else their centres stay fixed)
  Eigen::Vector3d p_TImu_T = Eigen::Vector3d(-0.02557, 0.0, 0.04232);
  // Sensor noise (standard deviations per sample) and biases; seed for all of it.
  uint64_t seed = 1;
  double gyro_noise = 0.005;           // rad/s
  double accel_noise = 0.05;           // m/s²
  double accel_bias = 0.02;            // m/s², a constant per axis drawn ±accel_bias
  double attitude_noise = 0.001;       // rad, white on the IMU attitude estimate
  double attitude_bias = 0.003;        // rad, a constant roll/pitch error drawn ±attitude_bias
  double joint_position_noise = 2e-4;  // rad
  double joint_velocity_noise = 0.03;  // rad/s
  double joint_offset = 0.005;  // rad, a constant encoder calibration error per joint drawn ±joint_offset
  // Foot slip: each stance slides its foot horizontally by a random vector (σ per axis), spread over the
  // stance with a smoothstep (the contact point moves at ~σ / stance time), the drift source legged odometry
  // cannot see.
  double slip_sigma = 0.002;  // m
};

struct GaitSample {
  double t = 0.0;
  ipc::Go2State state{};  // what the estimator reads (noisy)
  ContactInput contact;   // the schedule
  // Truth.
  Eigen::Vector3d p_WT_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_WT_W = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_WT = Eigen::Matrix3d::Identity();
  Eigen::Vector3d w_WT_T = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, 4> p_WFoot_W = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                              Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<double, 12> q{};
};

// Samples at t = k dt, k = 0 … duration/dt. Throws std::runtime_error if the leg IK fails (unreachable foot).
std::vector<GaitSample> GenerateGait(const model::Model<double, 16>& robot, const GaitConfig& config);

// The shipped robot model (config/robot/go2_kinova.yaml), loaded once.
const model::Model<double, 16>& ShippedRobot();

}  // namespace locomanip::wbc::testing
