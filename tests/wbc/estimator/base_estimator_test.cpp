// Claims about locomanip::wbc::Estimator, checked on synthetic trot data generated from the robot model
// itself (wbc/estimator/testing/synthetic_gait.hpp: known trunk trajectory, leg IK, rolling sphere feet, IMU
// synthesised with the full lever arm, seeded sensor noise and biases). The generator is cross-checked first
// against the model and against its own derivatives. Figures are printed and recorded as test properties.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "alloc_guard.hpp"
#include "ipc/message.hpp"
#include "locomanip/model/algorithms.hpp"
#include "locomanip/model/ordering.hpp"
#include "wbc/estimator/base_estimator.hpp"
#include "wbc/estimator/estimate_message.hpp"
#include "wbc/estimator/testing/synthetic_gait.hpp"

namespace locomanip::wbc {
namespace {

using testing::GaitConfig;
using testing::GaitSample;
using testing::GenerateGait;
using testing::ShippedRobot;

// Error figures of one run, from t_settle on.
struct RunResult {
  double v_rms = 0;           // ‖v̂ − v‖ RMS, m/s
  double v_max = 0;           // max ‖v̂ − v‖
  double z_max = 0;           // max |ẑ − z|, m
  double xy_final = 0;        // ‖p̂_xy − p_xy‖ at the end, m
  double distance = 0;        // horizontal distance walked, m
  double nees_v_mean = 0;     // mean of eᵥᵀ P_vv⁻¹ eᵥ (3 dof: 3 when consistent)
  double within_3_sigma = 0;  // fraction of velocity components with |e| < 3σ
  double max_dv_step = 0;     // max ‖(v̂_k − v̂_k−1) − (v_k − v_k−1)‖ over steps, m/s
  double max_dp_step = 0;     // max ‖(p̂_k − p̂_k−1) − (p_k − p_k−1)‖, m
  std::vector<EstimatorStatus> status;
};

RunResult RunEstimator(const std::vector<GaitSample>& samples, const EstimatorOptions& options, double dt,
                       double t_settle = 1.0, Estimator* out = nullptr) {
  Estimator local;
  Estimator& est = out ? *out : local;
  est.Configure(ShippedRobot(), options);
  RunResult r;
  double se = 0, nees = 0;
  int n = 0, within = 0;
  Eigen::Vector3d v_prev = Eigen::Vector3d::Zero(), p_prev = Eigen::Vector3d::Zero();
  bool have_prev = false;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const GaitSample& s = samples[k];
    const EstimatorStatus st = est.Update(s.state, s.contact, dt);
    r.status.push_back(st);
    const BaseStateEstimate& e = est.estimate();
    if (k > 0) r.distance += (s.p_WT_W - samples[k - 1].p_WT_W).head<2>().norm();
    if (s.t < t_settle || !e.valid) {
      have_prev = false;
      continue;
    }
    const Eigen::Vector3d ev = e.v_WT_W - s.v_WT_W;
    se += ev.squaredNorm();
    r.v_max = std::max(r.v_max, ev.norm());
    r.z_max = std::max(r.z_max, std::abs(e.p_WT_W.z() - s.p_WT_W.z()));
    const Eigen::Matrix3d Pvv = est.covariance().block<3, 3>(3, 3);
    nees += ev.dot(Pvv.ldlt().solve(ev));
    for (int i = 0; i < 3; ++i) within += std::abs(ev(i)) < 3 * std::sqrt(Pvv(i, i)) ? 1 : 0;
    if (have_prev && IsUsable(st) && st != EstimatorStatus::kInitialized &&
        st != EstimatorStatus::kDiverged) {
      r.max_dv_step =
          std::max(r.max_dv_step, ((e.v_WT_W - v_prev) - (s.v_WT_W - samples[k - 1].v_WT_W)).norm());
      r.max_dp_step =
          std::max(r.max_dp_step, ((e.p_WT_W - p_prev) - (s.p_WT_W - samples[k - 1].p_WT_W)).norm());
    }
    v_prev = e.v_WT_W;
    p_prev = e.p_WT_W;
    have_prev = true;
    ++n;
  }
  r.v_rms = std::sqrt(se / std::max(1, n));
  r.nees_v_mean = nees / std::max(1, n);
  r.within_3_sigma = static_cast<double>(within) / std::max(1, 3 * n);
  r.xy_final = (est.estimate().p_WT_W - samples.back().p_WT_W).head<2>().norm();
  return r;
}

void Report(const char* label, const RunResult& r) {
  std::printf(
      "[%s] v_rms %.4f m/s, v_max %.4f, z_max %.4f m, xy_final %.4f m over %.2f m (%.2f %%), NEES_v %.2f, "
      "within 3σ %.3f, max step jump dv %.4f m/s dp %.5f m\n",
      label, r.v_rms, r.v_max, r.z_max, r.xy_final, r.distance, 100 * r.xy_final / std::max(1e-9, r.distance),
      r.nees_v_mean, r.within_3_sigma, r.max_dv_step, r.max_dp_step);
  const std::string l(label);
  ::testing::Test::RecordProperty(l + " v_rms", std::to_string(r.v_rms));
  ::testing::Test::RecordProperty(l + " xy_drift_per_m",
                                  std::to_string(r.xy_final / std::max(1e-9, r.distance)));
  ::testing::Test::RecordProperty(l + " z_max", std::to_string(r.z_max));
  ::testing::Test::RecordProperty(l + " nees_v", std::to_string(r.nees_v_mean));
}

GaitConfig NoiseFree(GaitConfig c) {
  c.gyro_noise = c.accel_noise = c.accel_bias = c.attitude_noise = c.attitude_bias = 0;
  c.joint_position_noise = c.joint_velocity_noise = c.joint_offset = c.slip_sigma = 0;
  return c;
}

// ---- The generator itself ----

// The synthetic data are what the model says: FK of the true joint angles at the true trunk pose puts the
// feet where the generator placed them, the sampled positions integrate the sampled velocities, and stance
// feet only move by rolling (their lowest point does not slide).
TEST(SyntheticGait, AgreesWithTheModelAndItsOwnDerivatives) {
  GaitConfig c;
  c.duration_s = 3;
  c.slip_sigma = 0;
  c.joint_offset = 0;
  const auto samples = GenerateGait(ShippedRobot(), c);
  const auto& robot = ShippedRobot();
  model::Data<double, 16> data(robot);
  // World placement of every calf at every sample, by FK of the model at the true pose.
  std::vector<std::array<Eigen::Matrix3d, 4>> R_calf(samples.size());
  double fk_err = 0, v_err = 0, roll_max = 0, slip_max = 0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const GaitSample& s = samples[k];
    Eigen::Matrix<double, 23, 1> q = Eigen::Matrix<double, 23, 1>::Zero();
    q.head<3>() = s.p_WT_W;
    const Eigen::Quaterniond quat(s.R_WT);
    q(3) = quat.w(), q(4) = quat.x(), q(5) = quat.y(), q(6) = quat.z();
    for (int i = 0; i < 12; ++i) q(7 + i) = s.q[i];
    model::ForwardKinematics(robot, data, q);
    for (int leg = 0; leg < 4; ++leg) {
      const int f = robot.FrameId(std::string(model::kLegNames[leg]) + "_foot");
      fk_err = std::max(fk_err, (model::FramePosition(robot, data, f) - s.p_WFoot_W[leg]).norm());
      R_calf[k][leg] = model::FrameRotation(robot, data, f);
    }
  }
  for (std::size_t k = 1; k + 1 < samples.size(); ++k) {
    const GaitSample& s = samples[k];
    for (int leg = 0; leg < 4; ++leg) {
      if (!(samples[k - 1].contact.stance[leg] && s.contact.stance[leg] &&
            samples[k + 1].contact.stance[leg])) {
        continue;
      }
      EXPECT_NEAR(s.p_WFoot_W[leg].z(), c.foot_radius, 1e-12);
      roll_max = std::max(roll_max, (s.p_WFoot_W[leg] - samples[k - 1].p_WFoot_W[leg]).norm());
      // No slip: the calf's material point at the contact (ρ below the centre) has zero velocity.
      const Eigen::AngleAxisd d(R_calf[k + 1][leg] * R_calf[k - 1][leg].transpose());
      const Eigen::Vector3d w = d.angle() * d.axis() / (2 * c.dt);
      const Eigen::Vector3d v_centre =
          (samples[k + 1].p_WFoot_W[leg] - samples[k - 1].p_WFoot_W[leg]) / (2 * c.dt);
      slip_max = std::max(slip_max, (v_centre + w.cross(Eigen::Vector3d(0, 0, -c.foot_radius))).norm());
    }
    const Eigen::Vector3d v_fd = (samples[k + 1].p_WT_W - samples[k - 1].p_WT_W) / (2 * c.dt);
    v_err = std::max(v_err, (v_fd - s.v_WT_W).norm());
  }
  std::printf(
      "FK error %.2e m, |p central difference − v| %.2e m/s, max stance centre roll per step %.2e m, "
      "max contact-point slip %.2e m/s\n",
      fk_err, v_err, roll_max, slip_max);
  EXPECT_LT(fk_err, 1e-10);
  EXPECT_LT(v_err, 1e-4);
  EXPECT_GT(roll_max, 1e-5);  // the feet do roll
  EXPECT_LT(roll_max, 1e-3);
  EXPECT_LT(slip_max, 1e-3);
}

// ---- Accuracy ----

// Without sensor noise the only modelling errors left are the neglected tangential lever-arm term ω̇ × r and
// the discretisation: the velocity is exact to a few mm/s.
TEST(BaseEstimator, NoiseFreeTrotGivesMillimetrePerSecondVelocity) {
  GaitConfig c = NoiseFree(GaitConfig{});
  const RunResult r = RunEstimator(GenerateGait(ShippedRobot(), c), EstimatorOptions{}, c.dt);
  Report("noise-free trot", r);
  EXPECT_LT(r.v_rms, 0.01);
  EXPECT_LT(r.z_max, 0.003);
}

// The tracker's claim: trotting at 0.5 m/s while turning at 0.1 rad/s with realistic noise (gyro 0.005 rad/s,
// accelerometer 0.05 m/s² + 0.02 bias, attitude 0.001 rad + 0.003 tilt bias, encoders 2e-4 rad, joint rates
// 0.03 rad/s), the velocity RMS error is below 0.05 m/s — over several seeds.
TEST(BaseEstimator, VelocityRmsErrorBelow5cmPerSecondWhileTrotting) {
  for (uint64_t seed : {1u, 2u, 3u}) {
    GaitConfig c;
    c.seed = seed;
    const RunResult r = RunEstimator(GenerateGait(ShippedRobot(), c), EstimatorOptions{}, c.dt);
    Report(("trot seed " + std::to_string(seed)).c_str(), r);
    EXPECT_LT(r.v_rms, 0.05) << "seed " << seed;
    EXPECT_LT(r.v_max, 0.2) << "seed " << seed;
  }
}

// Faster and sideways: 1.0 m/s forward, 0.2 m/s lateral, 0.3 rad/s turn.
TEST(BaseEstimator, VelocityRmsErrorBelow5cmPerSecondAtOneMetrePerSecond) {
  GaitConfig c;
  c.forward_speed = 1.0;
  c.lateral_speed = 0.2;
  c.yaw_rate = 0.3;
  c.gait_period = 0.4;
  const RunResult r = RunEstimator(GenerateGait(ShippedRobot(), c), EstimatorOptions{}, c.dt);
  Report("trot 1.0 m/s", r);
  EXPECT_LT(r.v_rms, 0.05);
}

// Position is integrated (x, y unobservable): with 2 mm of random slip per stance and 0.005 rad encoder
// offsets the horizontal drift after 20 s (9.75 m) stays below 1 % of the distance walked, and with the
// flat-ground height measurement the trunk height error stays below 1 cm.
TEST(BaseEstimator, HorizontalDriftBelowOnePercentOfDistanceWalked) {
  for (uint64_t seed : {1u, 2u, 3u}) {
    GaitConfig c;
    c.seed = seed;
    c.duration_s = 20;
    const RunResult r = RunEstimator(GenerateGait(ShippedRobot(), c), EstimatorOptions{}, c.dt);
    Report(("drift seed " + std::to_string(seed)).c_str(), r);
    EXPECT_GT(r.distance, 8.0);
    EXPECT_LT(r.xy_final / r.distance, 0.01) << "seed " << seed;
    EXPECT_LT(r.z_max, 0.01) << "seed " << seed;
  }
}

// The feet of the Go2 are spheres that roll through the stance; ignoring it (foot_radius = 0: point feet)
// makes the kinematics disagree with the IMU and biases the position. The rolling terms remove that.
TEST(BaseEstimator, RollingFootCompensationReducesDrift) {
  GaitConfig c = NoiseFree(GaitConfig{});
  c.duration_s = 20;
  const auto samples = GenerateGait(ShippedRobot(), c);
  EstimatorOptions with, without;
  without.foot_radius = 0;
  const RunResult a = RunEstimator(samples, with, c.dt);
  const RunResult b = RunEstimator(samples, without, c.dt);
  Report("rolling compensated", a);
  Report("point-foot model", b);
  EXPECT_LT(a.xy_final, 0.5 * b.xy_final);
  EXPECT_LT(a.v_rms, b.v_rms);
}

// Standing still (all legs in stance, no sway): zero velocity to a few mm/s and the trunk height from
// kinematics.
TEST(BaseEstimator, StandingStillHoldsZeroVelocityAndKinematicHeight) {
  GaitConfig c;
  c.duty = 1.0;
  c.forward_speed = c.lateral_speed = c.yaw_rate = 0;
  c.roll_amplitude = c.pitch_amplitude = c.height_amplitude = 0;
  c.body_height = 0.288;
  const auto samples = GenerateGait(ShippedRobot(), c);
  Estimator est;
  const RunResult r = RunEstimator(samples, EstimatorOptions{}, c.dt, 1.0, &est);
  Report("standing", r);
  EXPECT_LT(r.v_max, 0.02);
  EXPECT_LT(r.z_max, 0.003);
  EXPECT_LT(r.xy_final, 0.01);
  for (int leg = 0; leg < 4; ++leg) EXPECT_TRUE(est.estimate().contact[leg]);
}

// ---- Consistency ----

// The covariance reflects the errors. With noise parameters matched to the generator's sensors (joint-rate
// noise 0.03 rad/s through ~0.25 m legs plus ~7 mm/s slip → 0.015 m/s; accelerometer noise, bias, tilt × g
// and the unmodelled ω̇ × r (0.24 m/s² at 2 Hz) → 0.1 (m/s²)/√Hz) the velocity NEES averages near its 3
// degrees of freedom (within a factor 2: the data have biases and coloured errors a white-noise model does
// not know). With the shipped defaults — chosen for the real robot's impacts and joint-rate noise — the
// filter is conservative on these data: NEES below 3 and ≥ 99 % of the velocity components within 3σ.
TEST(BaseEstimator, VelocityCovarianceReflectsTheErrors) {
  for (uint64_t seed : {1u, 2u, 3u}) {
    GaitConfig c;
    c.seed = seed;
    const auto samples = GenerateGait(ShippedRobot(), c);
    EstimatorOptions matched;
    matched.accel_noise_density = 0.1;
    matched.kinematic_velocity_noise = 0.015;
    const RunResult m = RunEstimator(samples, matched, c.dt);
    Report(("matched noise, seed " + std::to_string(seed)).c_str(), m);
    EXPECT_GT(m.nees_v_mean, 1.5) << "seed " << seed;
    EXPECT_LT(m.nees_v_mean, 6.0) << "seed " << seed;
    EXPECT_GT(m.within_3_sigma, 0.95) << "seed " << seed;
    const RunResult d = RunEstimator(samples, EstimatorOptions{}, c.dt);
    Report(("default noise, seed " + std::to_string(seed)).c_str(), d);
    EXPECT_LT(d.nees_v_mean, 3.0) << "seed " << seed;
    EXPECT_GT(d.within_3_sigma, 0.99) << "seed " << seed;
  }
}

// ---- Contact switching ----

// Touchdown and lift-off do not make the estimate jump: relative to the true motion, the velocity changes by
// less than 2 cm/s and the position by less than 0.1 mm from one 2 ms step to the next, every step of a 10 s
// trot with 40 touchdowns per leg.
TEST(BaseEstimator, ContactSwitchingProducesNoJumps) {
  GaitConfig c;
  const auto samples = GenerateGait(ShippedRobot(), c);
  const RunResult smooth = RunEstimator(samples, EstimatorOptions{}, c.dt);
  EstimatorOptions hard;
  hard.trust_window = 0;
  const RunResult abrupt = RunEstimator(samples, hard, c.dt);
  Report("trust ramp 0.15", smooth);
  Report("no trust ramp", abrupt);
  EXPECT_LT(smooth.max_dv_step, 0.02);
  EXPECT_LT(smooth.max_dp_step, 1e-4);
}

// ---- Robustness ----

// NaN in the IMU: the sample is refused (kInvalidInput, estimate().valid false, the filter reset), the next
// valid sample re-initialises from kinematics (kInitialized) at the last horizontal position, and 0.5 s later
// the velocity error is back under 5 cm/s.
TEST(BaseEstimator, NanInputResetsAndRecovers) {
  GaitConfig c;
  auto samples = GenerateGait(ShippedRobot(), c);
  const std::size_t bad = 2000;  // t = 4 s
  samples[bad].state.imu_gyro[1] = std::numeric_limits<float>::quiet_NaN();
  samples[bad + 1].state.q[4] = std::numeric_limits<float>::infinity();
  Estimator est;
  est.Configure(ShippedRobot(), EstimatorOptions{});
  Eigen::Vector3d p_before = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const EstimatorStatus st = est.Update(samples[k].state, samples[k].contact, c.dt);
    if (k == 0) {
      EXPECT_EQ(st, EstimatorStatus::kInitialized);
    }
    if (k == bad - 1) p_before = est.estimate().p_WT_W;
    if (k == bad || k == bad + 1) {
      EXPECT_EQ(st, EstimatorStatus::kInvalidInput);
      EXPECT_FALSE(est.estimate().valid);
    }
    if (k == bad + 2) {
      EXPECT_EQ(st, EstimatorStatus::kInitialized);
      EXPECT_TRUE(est.estimate().valid);
      EXPECT_LT((est.estimate().p_WT_W - p_before).head<2>().norm(), 0.01);
      EXPECT_NEAR(est.estimate().p_WT_W.z(), samples[k].p_WT_W.z(), 0.01);
    }
    if (k > bad + 2 && k < bad + 250) {
      EXPECT_TRUE(IsUsable(st));
    }
    if (k >= bad + 250 && k < bad + 500) {
      EXPECT_LT((est.estimate().v_WT_W - samples[k].v_WT_W).norm(), 0.05) << "k " << k;
    }
  }
  EXPECT_EQ(est.counters().invalid_inputs, 2u);
  EXPECT_EQ(est.counters().divergences, 0u);
}

TEST(BaseEstimator, BadDtZeroQuaternionAndNanPhaseAreInvalidInput) {
  GaitConfig c;
  c.duration_s = 0.1;
  const auto samples = GenerateGait(ShippedRobot(), c);
  Estimator est;
  EXPECT_EQ(est.Update(samples[0].state, samples[0].contact, c.dt), EstimatorStatus::kNotConfigured);
  est.Configure(ShippedRobot(), EstimatorOptions{});
  EXPECT_EQ(est.Update(samples[0].state, samples[0].contact, c.dt), EstimatorStatus::kInitialized);
  EXPECT_EQ(est.Update(samples[1].state, samples[1].contact, 0.0), EstimatorStatus::kInvalidInput);
  EXPECT_EQ(est.Update(samples[1].state, samples[1].contact, 1.0), EstimatorStatus::kInvalidInput);
  ipc::Go2State zero_quat = samples[2].state;
  zero_quat.imu_quat[0] = zero_quat.imu_quat[1] = zero_quat.imu_quat[2] = zero_quat.imu_quat[3] = 0;
  EXPECT_EQ(est.Update(zero_quat, samples[2].contact, c.dt), EstimatorStatus::kInvalidInput);
  ContactInput nan_phase = samples[3].contact;
  nan_phase.stance = {true, true, true, true};
  nan_phase.stance_phase[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(est.Update(samples[3].state, nan_phase, c.dt), EstimatorStatus::kInvalidInput);
  EXPECT_EQ(est.Update(samples[4].state, samples[4].contact, c.dt), EstimatorStatus::kInitialized);
  EXPECT_EQ(est.Update(samples[5].state, samples[5].contact, c.dt), EstimatorStatus::kOk);
  EXPECT_EQ(est.counters().invalid_inputs, 4u);
}

// A moderate accelerometer fault (+20 m/s² on x for 0.3 s) is outvoted by the legs: no reset, and the
// velocity error stays bounded (< 0.15 m/s) and is back under 5 cm/s within 0.5 s of the fault's end.
TEST(BaseEstimator, ModerateAccelerometerFaultIsOutvotedByTheLegs) {
  GaitConfig c;
  auto samples = GenerateGait(ShippedRobot(), c);
  const std::size_t begin = 1500, end = 1650;
  for (std::size_t k = begin; k < end; ++k) samples[k].state.imu_acc[0] += 20.0f;
  Estimator est;
  est.Configure(ShippedRobot(), EstimatorOptions{});
  double err_max = 0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const EstimatorStatus st = est.Update(samples[k].state, samples[k].contact, c.dt);
    EXPECT_TRUE(IsUsable(st));
    const double err = (est.estimate().v_WT_W - samples[k].v_WT_W).norm();
    if (k >= begin && k < end + 250) err_max = std::max(err_max, err);
    if (k >= end + 250 && k < end + 500) {
      EXPECT_LT(err, 0.05) << "k " << k;
    }
  }
  std::printf("20 m/s² fault: max velocity error %.3f m/s, resets %llu, rejected %llu\n", err_max,
              static_cast<unsigned long long>(est.counters().divergences),
              static_cast<unsigned long long>(est.counters().rejected_measurements));
  EXPECT_LT(err_max, 0.15);
  EXPECT_EQ(est.counters().divergences, 0u);
}

// A saturated accelerometer (+150 m/s² on x for 0.1 s) contradicts every stance leg: their rows are gated,
// the innovation average crosses the divergence threshold, the filter reports kDiverged and re-initialises
// from kinematics; 0.5 s after the fault the velocity error is back under 5 cm/s.
TEST(BaseEstimator, SaturatedAccelerometerIsDetectedAsDivergenceAndRecovered) {
  GaitConfig c;
  auto samples = GenerateGait(ShippedRobot(), c);
  const std::size_t begin = 1500, end = 1550;
  for (std::size_t k = begin; k < end; ++k) samples[k].state.imu_acc[0] += 150.0f;
  Estimator est;
  est.Configure(ShippedRobot(), EstimatorOptions{});
  bool diverged = false;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const EstimatorStatus st = est.Update(samples[k].state, samples[k].contact, c.dt);
    if (k >= begin && k < end + 50) diverged = diverged || st == EstimatorStatus::kDiverged;
    if (k >= end + 250 && k < end + 500) {
      EXPECT_LT((est.estimate().v_WT_W - samples[k].v_WT_W).norm(), 0.05) << "k " << k;
    }
  }
  std::printf("150 m/s² fault: divergences %llu, rejected velocity measurements %llu\n",
              static_cast<unsigned long long>(est.counters().divergences),
              static_cast<unsigned long long>(est.counters().rejected_measurements));
  EXPECT_TRUE(diverged);
  EXPECT_GE(est.counters().divergences, 1u);
  EXPECT_GT(est.counters().rejected_measurements, 0u);
}

// A wrong schedule (FR declared in stance all the time, while it really swings) is caught by the kinematic
// contact guess while the foot is high: the error stays far below the one without the guess.
TEST(BaseEstimator, KinematicContactGuessLimitsAWrongSchedule) {
  GaitConfig c;
  auto samples = GenerateGait(ShippedRobot(), c);
  for (auto& s : samples) {
    s.contact.stance[model::kFR] = true;
    s.contact.stance_phase[model::kFR] = 0.5;
  }
  EstimatorOptions guess, blind;
  blind.kinematic_contact_guess = false;
  const RunResult a = RunEstimator(samples, guess, c.dt);
  const RunResult b = RunEstimator(samples, blind, c.dt);
  Report("wrong schedule, guess", a);
  Report("wrong schedule, no guess", b);
  EXPECT_LT(a.v_rms, 0.1);
  EXPECT_LT(a.v_rms, b.v_rms);
}

// The foot force sensor vetoes a scheduled stance foot that carries no load: with FR "in stance" all the time
// (its swings look like stance to the schedule, as a late touchdown's last centimetres do) and the kinematic
// guess off, the sensor alone brings the error back to that of the right schedule. Loads are 100 in stance
// and 0 ± 3 in swing (the sensor's units); the force never adds a contact the schedule does not have.
TEST(BaseEstimator, FootForceVetoesAScheduledFootInTheAir) {
  GaitConfig c;
  auto right = GenerateGait(ShippedRobot(), c);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 3.0);
  for (auto& s : right) {
    for (int leg = 0; leg < 4; ++leg)
      s.state.foot_force[leg] =
          static_cast<int16_t>(std::lround((s.contact.stance[leg] ? 100.0 : 0.0) + noise(rng)));
  }
  auto wrong = right;
  for (auto& s : wrong) {
    s.contact.stance[model::kFR] = true;
    s.contact.stance_phase[model::kFR] = 0.5;
  }
  EstimatorOptions sensor, blind;
  sensor.kinematic_contact_guess = blind.kinematic_contact_guess = false;
  sensor.foot_force_contact = true;
  const RunResult reference = RunEstimator(right, blind, c.dt);
  const RunResult a = RunEstimator(wrong, sensor, c.dt);
  const RunResult b = RunEstimator(wrong, blind, c.dt);
  Report("right schedule, no sensor", reference);
  Report("wrong schedule, foot force", a);
  Report("wrong schedule, no foot force", b);
  EXPECT_LT(a.v_rms, 1.1 * reference.v_rms);
  EXPECT_GT(b.v_rms, 3.0 * reference.v_rms);
  // A loaded foot that the schedule has in swing stays out.
  auto loaded_swing = right;
  for (auto& s : loaded_swing) s.state.foot_force[model::kFR] = 100;
  const RunResult d = RunEstimator(loaded_swing, sensor, c.dt);
  Report("right schedule, FR always loaded", d);
  EXPECT_NEAR(d.v_rms, RunEstimator(right, sensor, c.dt).v_rms, 1e-12);
}

// On a 5.7° slope (0.1 m per m, 0.4 m climbed) the flat-ground height measurement is wrong by construction;
// the touchdown-height reference follows the terrain and keeps the trunk height error at centimetres.
TEST(BaseEstimator, TouchdownHeightReferenceFollowsASlope) {
  GaitConfig c;
  c.ground_slope = 0.1;
  c.yaw_rate = 0;
  const auto samples = GenerateGait(ShippedRobot(), c);
  EstimatorOptions touchdown;
  touchdown.height_reference = FootHeightReference::kTouchdown;
  const RunResult a = RunEstimator(samples, touchdown, c.dt);
  Report("slope, touchdown reference", a);
  EXPECT_LT(a.z_max, 0.03);
  EXPECT_LT(a.v_rms, 0.05);
  EstimatorOptions flat;
  const RunResult b = RunEstimator(samples, flat, c.dt);
  Report("slope, flat-ground reference", b);
  EXPECT_GT(b.z_max, 0.1);  // the documented limitation of kFlatGround
}

// ---- Real-time contract ----

TEST(BaseEstimator, UpdateDoesNotAllocate) {
  GaitConfig c;
  c.duration_s = 2;
  auto samples = GenerateGait(ShippedRobot(), c);
  samples[600].state.imu_acc[2] = std::numeric_limits<float>::quiet_NaN();        // reset path too
  for (std::size_t k = 700; k < 750; ++k) samples[k].state.imu_acc[0] += 150.0f;  // divergence path
  Estimator est;
  est.Configure(ShippedRobot(), EstimatorOptions{});
  est.Update(samples[0].state, samples[0].contact, c.dt);  // warm up
  ipc::BaseEstimate msg{};
  Eigen::Matrix<double, 23, 1> q = Eigen::Matrix<double, 23, 1>::Zero();
  Eigen::Matrix<double, 22, 1> v = Eigen::Matrix<double, 22, 1>::Zero();
  std::size_t allocations = 0;
  {
    test::AllocationGuard guard;
    for (std::size_t k = 1; k < samples.size(); ++k) {
      const EstimatorStatus st = est.Update(samples[k].state, samples[k].contact, c.dt);
      est.FillMessage(st, samples[k].state.header.stamp_ns, &msg);
      est.FillBaseCoordinates(q, v);
    }
    est.Reset();
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GE(est.counters().invalid_inputs, 1u);
  EXPECT_GE(est.counters().divergences, 1u);
}

// ---- Outputs ----

// Independent route: FK of the model at the estimated base pose (FillBaseCoordinates) and the measured joint
// angles lands on the estimated foot positions (to the kinematic noise), and the output's derived fields
// agree.
TEST(BaseEstimator, OutputsAgreeWithTheModelAtTheEstimatedPose) {
  GaitConfig c;
  c.duration_s = 3;
  const auto samples = GenerateGait(ShippedRobot(), c);
  Estimator est;
  est.Configure(ShippedRobot(), EstimatorOptions{});
  for (const auto& s : samples) est.Update(s.state, s.contact, c.dt);
  const auto& robot = ShippedRobot();
  Eigen::Matrix<double, 23, 1> q = Eigen::Matrix<double, 23, 1>::Zero();
  Eigen::Matrix<double, 22, 1> v = Eigen::Matrix<double, 22, 1>::Zero();
  est.FillBaseCoordinates(q, v);
  for (int i = 0; i < 12; ++i) q(7 + i) = samples.back().state.q[i];
  model::Data<double, 16> data(robot);
  model::ForwardKinematics(robot, data, q);
  const BaseStateEstimate& e = est.estimate();
  for (int leg = 0; leg < 4; ++leg) {
    const int f = robot.FrameId(std::string(model::kLegNames[leg]) + "_foot");
    EXPECT_LT((model::FramePosition(robot, data, f) - e.p_WFoot_W[leg]).norm(), 0.01) << "leg " << leg;
  }
  EXPECT_LT((e.R_WT - e.quat_WT.toRotationMatrix()).norm(), 1e-12);
  EXPECT_LT((e.R_WT * e.w_WT_T - e.w_WT_W).norm(), 1e-12);
  const Eigen::Matrix3d R_rpy = (Eigen::AngleAxisd(e.rpy.z(), Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(e.rpy.y(), Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(e.rpy.x(), Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
  EXPECT_LT((R_rpy - e.R_WT).norm(), 1e-12);
  EXPECT_LT((e.R_WT - samples.back().R_WT).norm(), 0.02);  // the IMU attitude, noise and tilt bias included
  EXPECT_EQ(v.segment<3>(3), e.w_WT_T);
  EXPECT_TRUE((e.covariance_diagonal.array() > 0).all());
}

static_assert(ipc::ShmMessage<ipc::BaseEstimate>);
static_assert(sizeof(ipc::BaseEstimate) == 400);
static_assert(alignof(ipc::BaseEstimate) == 8);

TEST(BaseEstimateMessage, CarriesTheEstimate) {
  GaitConfig c;
  c.duration_s = 1;
  const auto samples = GenerateGait(ShippedRobot(), c);
  Estimator est;
  est.Configure(ShippedRobot(), EstimatorOptions{});
  EstimatorStatus st = EstimatorStatus::kNotConfigured;
  for (const auto& s : samples) st = est.Update(s.state, s.contact, c.dt);
  ipc::BaseEstimate msg{};
  est.FillMessage(st, 1234, &msg);
  const BaseStateEstimate& e = est.estimate();
  EXPECT_EQ(msg.status, static_cast<uint32_t>(st));
  EXPECT_EQ(msg.sample_stamp_ns, 1234);
  EXPECT_EQ(msg.update_count, samples.size());
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(msg.position[i], e.p_WT_W(i));
    EXPECT_EQ(msg.linear_velocity[i], e.v_WT_W(i));
    EXPECT_EQ(msg.angular_velocity_body[i], e.w_WT_T(i));
  }
  EXPECT_EQ(msg.quat[0], e.quat_WT.w());
  for (int leg = 0; leg < 4; ++leg) {
    EXPECT_EQ(msg.foot_position[3 * leg + 2], e.p_WFoot_W[leg].z());
    EXPECT_EQ(((msg.contact_bits >> leg) & 1u) != 0, e.contact[leg]);
  }
  EXPECT_FLOAT_EQ(msg.covariance_diagonal[4], static_cast<float>(e.covariance_diagonal(4)));
}

TEST(BaseEstimator, ConfigureRejectsBadOptionsAndMissingFrames) {
  Estimator est;
  EstimatorOptions bad;
  bad.kinematic_velocity_noise = -1;
  EXPECT_THROW(est.Configure(ShippedRobot(), bad), std::invalid_argument);
  EstimatorOptions window;
  window.trust_window = 0.7;
  EXPECT_THROW(est.Configure(ShippedRobot(), window), std::invalid_argument);
  EstimatorOptions force;
  force.force_full_trust = force.force_zero_trust;
  EXPECT_THROW(est.Configure(ShippedRobot(), force), std::invalid_argument);
  EstimatorOptions frame;
  frame.foot_frames[2] = "no_such_foot";
  EXPECT_THROW(est.Configure(ShippedRobot(), frame), std::out_of_range);
  EXPECT_NO_THROW(est.Configure(ShippedRobot(), EstimatorOptions{}));
}

}  // namespace
}  // namespace locomanip::wbc
