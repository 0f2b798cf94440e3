// Base state estimator: the linear Kalman filter of MIT Cheetah 3 (Bledt, Powell, Katz, Di Carlo, Wensing,
// Kim, "MIT Cheetah 3: Design and Control of a Robust, Dynamic Quadruped Robot", IROS 2018, Sec. V-A), fusing
// the IMU with leg kinematics and a contact schedule. wbc/estimator/README.md has the equations in this
// code's notation, the noise parameters and why, and the limitations.
//
//   state   x = (p_WT_W, v_WT_W, p_WF1_W, …, p_WF4_W) ∈ ℝ¹⁸      (trunk origin, its velocity, foot sphere
//   centres;
//                                                                  world axes; legs FR, FL, RR, RL)
//   predict p⁺ = p + v dt + ½ a dt²,  v⁺ = v + a dt,  a = R_WT (f_imu − ω×(ω×r_imu)) + g
//           p_Fi⁺ = p_Fi + u_roll,i dt (stance: foot rolling, else 0); process noise: small in stance, large
//           in swing
//   measure p_Fi − p = R_WT FK_i(q)                                      (every leg)
//           v = −R_WT (J_i(q) q̇ + ω_T × FK_i(q)) + ω_calf,i × r_foot e_z  (stance legs, weight = contact
//           trust) p_Fi,z = h_ground + r_foot                                   (stance legs, weight =
//           contact trust)
//   orientation R_WT and ω from the IMU directly (not filtered).
//
// Model/data split (style.md): Configure copies the model and sizes everything; Update is noexcept, never
// allocates (tests/wbc/estimator checks it) and returns an EstimatorStatus; invalid input (NaN / Inf, dt out
// of range, zero quaternion) and divergence reset the filter, counted in counters().
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>

#include "ipc/messages/robot.hpp"
#include "locomanip/model/multibody.hpp"
#include "ipc/messages/estimate.hpp"

namespace locomanip::wbc {

inline constexpr int kEstimatorStates = 18;
using EstimatorVector = Eigen::Matrix<double, kEstimatorStates, 1>;
using EstimatorMatrix = Eigen::Matrix<double, kEstimatorStates, kEstimatorStates>;

// What the caller knows about contact, per leg FR, FL, RR, RL: the gait scheduler's plan (shared with the
// NMPC). The estimator turns it into a trust weight w ∈ [0, 1] per leg (smoothstep ramps over the first and
// last `trust_window` of the stance), optionally scaled down by its own kinematic guess (EstimatorOptions).
struct ContactInput {
  std::array<bool, 4> stance{};          // scheduled in contact
  std::array<double, 4> stance_phase{};  // progress through the current stance, [0, 1]; ignored in swing
  // Standing (no gait): all legs in stance at mid-phase, full trust.
  static ContactInput AllStance() noexcept {
    ContactInput c;
    c.stance = {true, true, true, true};
    c.stance_phase = {0.5, 0.5, 0.5, 0.5};
    return c;
  }
};

// How the stance foot height measurement p_Fi,z = h + r_foot chooses h.
enum class FootHeightReference : uint8_t {
  kFlatGround,  // h = EstimatorOptions::ground_height: base height observable, wrong on steps/blocks
  kTouchdown,   // h = the foot's own estimated height at touchdown: any terrain, base height a slow random
                // walk
};

// Typed options with documented defaults (style.md item 7). Noise figures are standard deviations; "density"
// ones are continuous-time (variance per second), turned into Q = σ² dt. README "Noise parameters" says why.
struct EstimatorOptions {
  std::array<const char*, 4> foot_frames = {"FR_foot", "FL_foot", "RR_foot", "RL_foot"};
  // Sphere radius of the feet, m. Used for the rolling-contact terms and the foot height (the state tracks
  // the sphere centre). 0 turns both off (point feet).
  double foot_radius = 0.022;
  // IMU site in the trunk frame, m (config/robot/go2_kinova.yaml `imu`): the centripetal term ω×(ω×r) of the
  // lever arm is removed from the accelerometer; the tangential term ω̇×r is neglected (README).
  Eigen::Vector3d p_TImu_T = Eigen::Vector3d(-0.02557, 0.0, 0.04232);
  bool compensate_imu_lever_arm = true;

  // Process noise.
  double accel_noise_density = 0.5;       // (m/s²)/√Hz on v: accelerometer noise, tilt error × g, ω̇×r
  double position_noise_density = 0.002;  // m/√s on p: ½ a dt² and integration errors
  double stance_foot_noise_density = 0.005;  // m/√s on a stance foot: slip and unmodelled rolling
  double swing_foot_noise_density = 5.0;     // m/√s on a swing foot: effectively free (follows kinematics)
  // Measurement noise.
  double kinematic_position_noise = 0.005;  // m, per axis: link lengths, encoder offsets, contact deformation
  double kinematic_velocity_noise =
      0.08;                         // m/s, per axis: joint-velocity noise × leg length, ω noise, impacts
  double foot_height_noise = 0.01;  // m: ground unevenness, foot compression
  // Contact trust: smoothstep ramp over this fraction of the stance at touchdown and at lift-off (Cheetah 3
  // uses a linear ramp over 0.2). Stance rows with trust below min_trust are skipped.
  double trust_window = 0.15;
  double min_trust = 0.01;
  // Kinematic contact guess: a scheduled stance foot that kinematics place this high above the ground
  // reference (late touchdown, a step down) loses trust, fully above zero_trust_height. It never adds contact
  // in swing.
  bool kinematic_contact_guess = true;
  double full_trust_height = 0.02;  // m
  double zero_trust_height = 0.05;  // m

  // Foot force sensor (LowState.foot_force, in the sensor's own units): a scheduled stance foot whose force
  // is below force_full_trust loses trust, fully at or below force_zero_trust. Why: the schedule alone trusts
  // a foot that lands late (a block's edge, a fast trot's brief flight) while it still swings down, and its
  // implied base velocity is then wrong by the foot's speed (measured on the realistic world, seed 79: 0.56 →
  // 1.65 m/s in 10 ms with no foot on the ground). Like the kinematic guess it never adds a contact in swing.
  // The thresholds must sit between the unloaded and the loaded reading of the robot's own sensors.
  bool foot_force_contact = false;
  double force_zero_trust = 10.0;
  double force_full_trust = 30.0;

  FootHeightReference height_reference = FootHeightReference::kFlatGround;
  double ground_height = 0.0;  // m, world z of the ground for kFlatGround (and the first touchdowns)

  // Robustness. A stance velocity row whose innovation exceeds gate_sigma·√S is not fused (slip, impact) and
  // counted. The exponential average (time constant nis_time_constant) of the normalised innovation squared
  // of the velocity rows (fused or not; 1 when consistent) above divergence_nis, a speed above max_speed, or
  // a non-finite state or covariance is a divergence: the filter re-initialises from kinematics.
  double gate_sigma = 6.0;
  double nis_time_constant = 0.2;  // s
  double divergence_nis = 25.0;
  double max_speed = 10.0;  // m/s
  // dt outside (0, max_dt] is invalid input.
  double max_dt = 0.05;  // s
  // Initial standard deviations (after Configure, Reset, or a reset by invalid input / divergence).
  double initial_position_sigma = 0.01;  // m (relative to the position the filter starts from)
  double initial_velocity_sigma = 0.1;   // m/s
  double initial_foot_sigma = 0.01;      // m
};

enum class EstimatorStatus : uint8_t {
  kOk = 0,        // predicted and corrected by at least one stance leg
  kPredictOnly,   // no leg trusted (flight, all legs gated): IMU integration only; drifts
  kInitialized,   // first valid sample after Configure / Reset / invalid input: state set from kinematics
  kDiverged,      // divergence detected: re-initialised from kinematics on this sample (estimate usable)
  kInvalidInput,  // NaN / Inf / bad dt / zero quaternion: nothing fused, filter reset, estimate().valid false
  kNotConfigured,  // Update before Configure
};
const char* ToString(EstimatorStatus s) noexcept;
// The estimate may be used by a controller after this status.
constexpr bool IsUsable(EstimatorStatus s) noexcept {
  return s == EstimatorStatus::kOk || s == EstimatorStatus::kPredictOnly ||
         s == EstimatorStatus::kInitialized || s == EstimatorStatus::kDiverged;
}

// The filter's output after an Update. W world, T trunk (Go2 base link); positions m, velocities m/s, rad/s.
struct BaseStateEstimate {
  bool valid = false;  // false before the first valid sample and after invalid input
  Eigen::Vector3d p_WT_W = Eigen::Vector3d::Zero();
  Eigen::Quaterniond quat_WT = Eigen::Quaterniond::Identity();
  Eigen::Matrix3d R_WT = Eigen::Matrix3d::Identity();
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();  // ZYX: R_WT = Rz(rpy.z) Ry(rpy.y) Rx(rpy.x)
  Eigen::Vector3d v_WT_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_WT_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_WT_T = Eigen::Vector3d::Zero();
  // Foot sphere centres, FR FL RR RL (zeroed explicitly: value-initialising an Eigen type does not zero it).
  std::array<Eigen::Vector3d, 4> p_WFoot_W = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                              Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<double, 4> contact_trust{};       // weight fused this step (schedule × kinematic guess)
  std::array<bool, 4> contact{};               // contact_trust ≥ 0.5
  double ground_height = 0.0;                  // the ground reference h used this step (mean over stance)
  EstimatorVector covariance_diagonal = EstimatorVector::Zero();
};

// Anomaly counters (MuJoCo d->warning style), since Configure.
struct EstimatorCounters {
  uint64_t updates = 0;
  uint64_t invalid_inputs = 0;
  uint64_t divergences = 0;
  uint64_t predict_only = 0;
  uint64_t rejected_measurements = 0;
};

class Estimator {
 public:
  Estimator() = default;

  // Setup: copies the model (the full robot: legs in SDK order, arm joints unused), finds the foot frames and
  // validates the options. Throws std::out_of_range (missing frame) or std::invalid_argument (bad option).
  void Configure(const model::Model<double, 16>& robot, const EstimatorOptions& options);

  // The next Update re-initialises from kinematics, at horizontal position `p_xy` (world). @realtime
  void Reset(const Eigen::Vector2d& p_xy = Eigen::Vector2d::Zero()) noexcept;

  // One filter step over dt seconds (the time since the previous sample) from a Go2 sample and the contact
  // schedule. Reads imu_quat, imu_gyro, imu_acc, q, dq, and foot_force when foot_force_contact. @realtime:
  // noexcept, no allocation.
  EstimatorStatus Update(const ipc::Go2State& state, const ContactInput& contact, double dt) noexcept;

  const BaseStateEstimate& estimate() const noexcept { return estimate_; }
  const EstimatorCounters& counters() const noexcept { return counters_; }
  const EstimatorVector& state() const noexcept { return x_; }
  const EstimatorMatrix& covariance() const noexcept { return P_; }
  const EstimatorOptions& options() const noexcept { return options_; }
  EstimatorStatus last_status() const noexcept { return last_status_; }
  // Exponential average of the velocity rows' normalised innovation squared (≈ 1 when consistent).
  double velocity_nis() const noexcept { return nis_average_; }

  // The base part of the model coordinates: q[0:7] = (p_WT_W, quat_WT w, x, y, z), v[0:6] = (ṗ_WT_W, ω_WT_T),
  // MuJoCo's freejoint order (model/README.md). @realtime
  void FillBaseCoordinates(Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> v) const noexcept;
  // The message for "wbc.estimate" (header left to the channel writer). @realtime
  void FillMessage(EstimatorStatus status, int64_t sample_stamp_ns, ipc::BaseEstimate* out) const noexcept;

 private:
  struct LegKinematics {
    Eigen::Vector3d r_T;       // FK_i(q): foot centre relative to the trunk origin, trunk axes
    Eigen::Vector3d rdot_T;    // J_i(q) q̇: its velocity from the joints, trunk axes
    Eigen::Vector3d w_calf_T;  // angular velocity of the calf relative to the trunk, trunk axes
  };

  bool InputIsValid(const ipc::Go2State& s, double dt) const noexcept;
  void ComputeKinematics(const ipc::Go2State& s) noexcept;
  void ComputeTrust(const ContactInput& contact, const ipc::Go2State& state) noexcept;
  void Initialize(const Eigen::Vector2d& p_xy) noexcept;
  void Predict(double dt) noexcept;
  // Scalar update with h = e_a − e_b (b < 0: h = e_a). Returns the normalised innovation squared ν²/S.
  double ScalarUpdate(int a, int b, double z, double r, bool gate, bool* rejected) noexcept;
  void PublishEstimate() noexcept;

  bool configured_ = false;
  EstimatorOptions options_;
  model::Model<double, 16> model_;
  model::Data<double, 16> data_;
  std::array<int, 4> foot_frame_{};
  std::array<int, 4> calf_link_{};
  Eigen::Matrix<double, 23, 1> q_fk_ = Eigen::Matrix<double, 23, 1>::Zero();
  Eigen::Matrix<double, 3, 22> J_foot_ = Eigen::Matrix<double, 3, 22>::Zero();

  // Filter state.
  bool initialized_ = false;
  Eigen::Vector2d reset_xy_ = Eigen::Vector2d::Zero();
  EstimatorVector x_ = EstimatorVector::Zero();
  EstimatorMatrix P_ = EstimatorMatrix::Identity();
  double nis_average_ = 1.0;
  std::array<bool, 4> was_stance_{};
  std::array<double, 4> touchdown_height_{};  // contact-point z at the last touchdown (kTouchdown)
  double terrain_height_ = 0.0;               // running ground reference for the contact guess

  // This sample's inputs, in the filter's terms.
  Eigen::Matrix3d R_WT_ = Eigen::Matrix3d::Identity();
  Eigen::Quaterniond quat_WT_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d w_T_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_W_ = Eigen::Vector3d::Zero();
  std::array<LegKinematics, 4> legs_{};
  std::array<double, 4> trust_{};
  std::array<bool, 4> scheduled_{};

  BaseStateEstimate estimate_;
  EstimatorCounters counters_;
  EstimatorStatus last_status_ = EstimatorStatus::kNotConfigured;
};

}  // namespace locomanip::wbc
