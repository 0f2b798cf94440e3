// The Cheetah 3 linear Kalman filter (base_estimator.hpp; equations in README.md). Measurements are fused one
// scalar row at a time: every row is h = e_a − e_b or h = e_a with independent noise, so the sequential
// update is the batch update exactly (linear model, diagonal R), costs O(18²) per row and needs no matrix
// inverse.
#include "wbc/estimator/base_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "locomanip/model/algorithms.hpp"
#include "locomanip/model/floating_arm.hpp"

namespace locomanip::wbc {
namespace {

constexpr int kP = 0;     // p_WT_W
constexpr int kV = 3;     // v_WT_W
constexpr int kFeet = 6;  // p_WFi_W at 6 + 3 i

constexpr int FootIndex(int leg, int axis) noexcept {
  return kFeet + 3 * leg + axis;
}

// 3x² − 2x³ on [0, 1], clamped: C¹ ramp from 0 to 1.
double Smoothstep(double x) noexcept {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

template <typename T>
bool AllFinite(const T* v, int n) noexcept {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(static_cast<double>(v[i]))) return false;
  }
  return true;
}

void RequirePositive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("EstimatorOptions::") + name + " must be finite and > 0, got " +
                                std::to_string(value));
  }
}
void RequireNonNegative(double value, const char* name) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("EstimatorOptions::") + name + " must be finite and >= 0, got " +
                                std::to_string(value));
  }
}

}  // namespace

const char* ToString(EstimatorStatus s) noexcept {
  switch (s) {
    case EstimatorStatus::kOk:
      return "ok";
    case EstimatorStatus::kPredictOnly:
      return "predict_only";
    case EstimatorStatus::kInitialized:
      return "initialized";
    case EstimatorStatus::kDiverged:
      return "diverged";
    case EstimatorStatus::kInvalidInput:
      return "invalid_input";
    case EstimatorStatus::kNotConfigured:
      return "not_configured";
  }
  return "?";
}

void Estimator::Configure(const model::Model<double, 16>& robot, const EstimatorOptions& options) {
  RequireNonNegative(options.foot_radius, "foot_radius");
  RequirePositive(options.accel_noise_density, "accel_noise_density");
  RequirePositive(options.position_noise_density, "position_noise_density");
  RequirePositive(options.stance_foot_noise_density, "stance_foot_noise_density");
  RequirePositive(options.swing_foot_noise_density, "swing_foot_noise_density");
  RequirePositive(options.kinematic_position_noise, "kinematic_position_noise");
  RequirePositive(options.kinematic_velocity_noise, "kinematic_velocity_noise");
  RequirePositive(options.foot_height_noise, "foot_height_noise");
  RequireNonNegative(options.trust_window, "trust_window");
  RequirePositive(options.min_trust, "min_trust");
  RequirePositive(options.gate_sigma, "gate_sigma");
  RequirePositive(options.nis_time_constant, "nis_time_constant");
  RequirePositive(options.divergence_nis, "divergence_nis");
  RequirePositive(options.max_speed, "max_speed");
  RequirePositive(options.max_dt, "max_dt");
  RequirePositive(options.initial_position_sigma, "initial_position_sigma");
  RequirePositive(options.initial_velocity_sigma, "initial_velocity_sigma");
  RequirePositive(options.initial_foot_sigma, "initial_foot_sigma");
  if (options.trust_window > 0.5) {
    throw std::invalid_argument(
        "EstimatorOptions::trust_window must be <= 0.5 (ramps at both stance ends), got " +
        std::to_string(options.trust_window));
  }
  if (!(options.zero_trust_height > options.full_trust_height)) {
    throw std::invalid_argument("EstimatorOptions::zero_trust_height must exceed full_trust_height");
  }
  if (!(options.force_full_trust > options.force_zero_trust) || !std::isfinite(options.force_full_trust) ||
      !std::isfinite(options.force_zero_trust)) {
    throw std::invalid_argument(
        "EstimatorOptions::force_full_trust must be finite and exceed force_zero_trust");
  }
  if (!options.p_TImu_T.allFinite() || !std::isfinite(options.ground_height)) {
    throw std::invalid_argument("EstimatorOptions::p_TImu_T and ground_height must be finite");
  }

  model_ = robot;
  data_ = model::Data<double, 16>(model_);
  for (int leg = 0; leg < 4; ++leg) {
    foot_frame_[leg] = model_.FrameId(options.foot_frames[leg]);  // throws std::out_of_range naming the frame
    calf_link_[leg] = model_.frames[foot_frame_[leg]].link;
    // The leg chain must consist of leg joints only (links 1..12 = SDK motors 0..11), which ordering.hpp and
    // BuildRobotModel guarantee for the shipped description.
    for (int k = calf_link_[leg]; k >= 1; k = model_.parent[k]) {
      if (k > ipc::kLegJoints) {
        throw std::invalid_argument(std::string("foot frame ") + options.foot_frames[leg] +
                                    " is not on a leg chain of the robot model");
      }
    }
  }
  options_ = options;
  configured_ = true;
  counters_ = EstimatorCounters{};
  terrain_height_ = options_.ground_height;
  touchdown_height_.fill(options_.ground_height);
  Reset(Eigen::Vector2d::Zero());
}

void Estimator::Reset(const Eigen::Vector2d& p_xy) noexcept {
  initialized_ = false;
  reset_xy_ = p_xy.allFinite() ? p_xy : Eigen::Vector2d::Zero();
  estimate_.valid = false;
}

bool Estimator::InputIsValid(const ipc::Go2State& s, double dt) const noexcept {
  if (!std::isfinite(dt) || !(dt > 0.0) || dt > options_.max_dt) return false;
  if (!AllFinite(s.imu_quat, 4) || !AllFinite(s.imu_gyro, 3) || !AllFinite(s.imu_acc, 3)) return false;
  if (!AllFinite(s.q, ipc::kLegJoints) || !AllFinite(s.dq, ipc::kLegJoints)) return false;
  double n2 = 0.0;
  for (float c : s.imu_quat) n2 += static_cast<double>(c) * c;
  return n2 > 0.25 && n2 < 2.25;  // |quat| in (0.5, 1.5): a unit quaternion up to float noise, not garbage
}

// FK with the trunk at the world origin with identity orientation, so "world" quantities of the model are
// trunk quantities: r_T = FK_i(q), ṙ_T = J_i(q) q̇ (the leg's 3 columns of the point Jacobian) and the calf's
// angular velocity relative to the trunk, Σ_k s_k q̇_k over the hinges of the leg chain (s_k = data.S_W[k]
// angular part).
void Estimator::ComputeKinematics(const ipc::Go2State& s) noexcept {
  q_fk_.setZero();
  q_fk_(3) = 1.0;
  for (int i = 0; i < ipc::kLegJoints; ++i) q_fk_(7 + i) = s.q[i];
  model::ForwardKinematics(model_, data_, q_fk_);
  for (int leg = 0; leg < 4; ++leg) {
    LegKinematics& k = legs_[leg];
    k.r_T = model::FramePosition(model_, data_, foot_frame_[leg]);
    model::FramePointJacobian(model_, data_, foot_frame_[leg], J_foot_);
    k.rdot_T.setZero();
    k.w_calf_T.setZero();
    for (int link = calf_link_[leg]; link >= 1; link = model_.parent[link]) {
      const double qd = s.dq[link - 1];  // link k ↔ SDK motor k − 1 (checked in Configure)
      k.rdot_T += J_foot_.col(5 + link) * qd;
      k.w_calf_T += data_.S_W[link].head<3>() * qd;
    }
  }
}

void Estimator::ComputeTrust(const ContactInput& contact, const ipc::Go2State& state) noexcept {
  const double window = options_.trust_window;
  for (int leg = 0; leg < 4; ++leg) {
    scheduled_[leg] = contact.stance[leg];
    if (!contact.stance[leg]) {
      trust_[leg] = 0.0;
      continue;
    }
    const double phase = std::clamp(contact.stance_phase[leg], 0.0, 1.0);
    double w = 1.0;
    if (window > 0.0) w = Smoothstep(phase / window) * Smoothstep((1.0 - phase) / window);
    // Kinematic guess: the foot's height above the ground reference from the current estimate and kinematics.
    if (options_.kinematic_contact_guess && initialized_ &&
        options_.height_reference == FootHeightReference::kFlatGround) {
      const double z_contact = x_(kP + 2) + (R_WT_ * legs_[leg].r_T)(2) - options_.foot_radius;
      const double above = z_contact - options_.ground_height;
      w *= 1.0 - Smoothstep((above - options_.full_trust_height) /
                            (options_.zero_trust_height - options_.full_trust_height));
    }
    if (options_.foot_force_contact) {
      w *= Smoothstep((state.foot_force[leg] - options_.force_zero_trust) /
                      (options_.force_full_trust - options_.force_zero_trust));
    }
    trust_[leg] = w;
  }
}

// Stance-leg measurements in world axes, shared by Initialize and the update:
//   base velocity   v = −R (ω_T × r_T + ṙ_T) + ω_calf,W × (ρ e_z)   (the contact point of a rolling sphere of
//                                                                    radius ρ has zero velocity)
//   foot centre velocity from rolling   u = ω_calf,W × (ρ e_z)
namespace {
struct LegWorld {
  Eigen::Vector3d r_W;     // R r_T
  Eigen::Vector3d v_base;  // base velocity implied by a non-slipping stance foot
  Eigen::Vector3d u_roll;  // velocity of the sphere centre while rolling
};

LegWorld LegInWorld(const Eigen::Matrix3d& R, const Eigen::Vector3d& w_T, const Eigen::Vector3d& r_T,
                    const Eigen::Vector3d& rdot_T, const Eigen::Vector3d& w_calf_T, double radius) noexcept {
  LegWorld out;
  out.r_W = R * r_T;
  const Eigen::Vector3d w_calf_W = R * (w_T + w_calf_T);
  out.u_roll = w_calf_W.cross(Eigen::Vector3d(0.0, 0.0, radius));
  out.v_base = -(R * (w_T.cross(r_T) + rdot_T)) + out.u_roll;
  return out;
}
}  // namespace

void Estimator::Initialize(const Eigen::Vector2d& p_xy) noexcept {
  // Legs to take the height and velocity from: the scheduled stance ones, or all four if none is (the robot
  // is then most likely lying or standing anyway); velocity zero in that case.
  int n_stance = 0;
  for (int leg = 0; leg < 4; ++leg) n_stance += scheduled_[leg] ? 1 : 0;
  const double h = options_.height_reference == FootHeightReference::kFlatGround ? options_.ground_height
                                                                                 : terrain_height_;
  double z_sum = 0.0;
  Eigen::Vector3d v_sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (int leg = 0; leg < 4; ++leg) {
    if (n_stance > 0 && !scheduled_[leg]) continue;
    const LegKinematics& k = legs_[leg];
    const LegWorld lw = LegInWorld(R_WT_, w_T_, k.r_T, k.rdot_T, k.w_calf_T, options_.foot_radius);
    z_sum += h + options_.foot_radius - lw.r_W(2);
    v_sum += lw.v_base;
    ++n;
  }
  x_.segment<2>(kP) = p_xy;
  x_(kP + 2) = z_sum / n;
  x_.segment<3>(kV) = n_stance > 0 ? Eigen::Vector3d(v_sum / n) : Eigen::Vector3d::Zero();
  for (int leg = 0; leg < 4; ++leg) {
    x_.segment<3>(FootIndex(leg, 0)) = x_.segment<3>(kP) + R_WT_ * legs_[leg].r_T;
    was_stance_[leg] = scheduled_[leg];
    touchdown_height_[leg] = h;
  }
  P_.setZero();
  const double sp = options_.initial_position_sigma, sv = options_.initial_velocity_sigma,
               sf = options_.initial_foot_sigma;
  for (int i = 0; i < 3; ++i) {
    P_(kP + i, kP + i) = sp * sp;
    P_(kV + i, kV + i) = sv * sv;
  }
  for (int i = kFeet; i < kEstimatorStates; ++i) P_(i, i) = sf * sf;
  nis_average_ = 1.0;
  initialized_ = true;
}

// x⁺ = F x + B a (+ rolling), P⁺ = F P Fᵀ + Q with F = [1 dt·1 0; 0 1 0; 0 0 1₁₂]. F P Fᵀ is applied as a row
// operation (rows p += dt·rows v) then the same column operation: O(18·6) instead of two 18³ products.
void Estimator::Predict(double dt) noexcept {
  x_.segment<3>(kP) += dt * x_.segment<3>(kV) + 0.5 * dt * dt * a_W_;
  x_.segment<3>(kV) += dt * a_W_;
  P_.block<3, kEstimatorStates>(kP, 0) += dt * P_.block<3, kEstimatorStates>(kV, 0);
  P_.block<kEstimatorStates, 3>(0, kP) += dt * P_.block<kEstimatorStates, 3>(0, kV);

  const double qp = options_.position_noise_density * options_.position_noise_density * dt;
  const double qv = options_.accel_noise_density * options_.accel_noise_density * dt;
  for (int i = 0; i < 3; ++i) {
    P_(kP + i, kP + i) += qp;
    P_(kV + i, kV + i) += qv;
  }
  const double st2 = options_.stance_foot_noise_density * options_.stance_foot_noise_density;
  const double sw2 = options_.swing_foot_noise_density * options_.swing_foot_noise_density;
  for (int leg = 0; leg < 4; ++leg) {
    // Variance blended by trust: σ² = σ_stance² + (1 − w) σ_swing² (Cheetah 3 scales by 1 + 100 (1 − w)).
    const double qf = (st2 + (1.0 - trust_[leg]) * sw2) * dt;
    for (int c = 0; c < 3; ++c) P_(FootIndex(leg, c), FootIndex(leg, c)) += qf;
    if (scheduled_[leg] && options_.foot_radius > 0.0) {
      const LegKinematics& k = legs_[leg];
      const LegWorld lw = LegInWorld(R_WT_, w_T_, k.r_T, k.rdot_T, k.w_calf_T, options_.foot_radius);
      x_.segment<3>(FootIndex(leg, 0)) += dt * lw.u_roll;
    }
  }
}

double Estimator::ScalarUpdate(int a, int b, double z, double r, bool gate, bool* rejected) noexcept {
  // P hᵀ, h x, S = h P hᵀ + r for h = e_a − e_b.
  EstimatorVector Ph = P_.col(a);
  double hx = x_(a);
  if (b >= 0) {
    Ph -= P_.col(b);
    hx -= x_(b);
  }
  const double S = Ph(a) - (b >= 0 ? Ph(b) : 0.0) + r;
  const double nu = z - hx;
  const double nis = nu * nu / S;
  if (gate && nis > options_.gate_sigma * options_.gate_sigma) {
    *rejected = true;
    return nis;
  }
  // K = P hᵀ / S;  x += K ν;  P −= K S Kᵀ = (P hᵀ)(P hᵀ)ᵀ / S (symmetric rank-1 downdate).
  x_.noalias() += (nu / S) * Ph;
  P_.noalias() -= (Ph / S) * Ph.transpose();
  return nis;
}

EstimatorStatus Estimator::Update(const ipc::Go2State& state, const ContactInput& contact,
                                  double dt) noexcept {
  if (!configured_) return last_status_ = EstimatorStatus::kNotConfigured;
  ++counters_.updates;
  bool contact_ok = true;
  for (int leg = 0; leg < 4; ++leg) {
    if (contact.stance[leg] && !std::isfinite(contact.stance_phase[leg])) contact_ok = false;
  }
  if (!contact_ok || !InputIsValid(state, dt)) {
    // Nothing of this sample is trusted: drop the filter, keep the horizontal position for continuity.
    ++counters_.invalid_inputs;
    if (initialized_ && x_.segment<2>(kP).allFinite()) reset_xy_ = x_.segment<2>(kP);
    initialized_ = false;
    estimate_.valid = false;
    return last_status_ = EstimatorStatus::kInvalidInput;
  }

  // Orientation and angular velocity straight from the IMU (its site is aligned with the trunk frame).
  quat_WT_ = Eigen::Quaterniond(state.imu_quat[0], state.imu_quat[1], state.imu_quat[2], state.imu_quat[3]);
  quat_WT_.normalize();
  R_WT_ = quat_WT_.toRotationMatrix();
  w_T_ = Eigen::Vector3d(state.imu_gyro[0], state.imu_gyro[1], state.imu_gyro[2]);
  // Trunk-origin acceleration: a = R (f − ω×(ω×r_imu)) + g   (f: specific force at the IMU, trunk axes).
  Eigen::Vector3d f_T(state.imu_acc[0], state.imu_acc[1], state.imu_acc[2]);
  if (options_.compensate_imu_lever_arm) f_T -= w_T_.cross(w_T_.cross(options_.p_TImu_T));
  a_W_ = R_WT_ * f_T + model_.gravity_W;

  ComputeKinematics(state);
  ComputeTrust(contact, state);

  EstimatorStatus status = EstimatorStatus::kOk;
  if (!initialized_) {
    Initialize(reset_xy_);
    status = EstimatorStatus::kInitialized;
  } else {
    Predict(dt);

    // Ground reference per stance leg: flat ground, or the contact-point height latched at touchdown (the
    // first sample of a stance with non-zero trust).
    std::array<double, 4> h{};
    for (int leg = 0; leg < 4; ++leg) {
      const bool stance_now = trust_[leg] > 0.0;
      if (options_.height_reference == FootHeightReference::kTouchdown && stance_now && !was_stance_[leg]) {
        touchdown_height_[leg] = x_(kP + 2) + (R_WT_ * legs_[leg].r_T)(2) - options_.foot_radius;
        terrain_height_ = touchdown_height_[leg];
      }
      was_stance_[leg] = stance_now;
      h[leg] = options_.height_reference == FootHeightReference::kFlatGround ? options_.ground_height
                                                                             : touchdown_height_[leg];
    }

    // Velocity rows first, gated against the prediction.
    const double rv = options_.kinematic_velocity_noise * options_.kinematic_velocity_noise;
    const double rp = options_.kinematic_position_noise * options_.kinematic_position_noise;
    const double rh = options_.foot_height_noise * options_.foot_height_noise;
    double nis_sum = 0.0;
    int nis_rows = 0, fused_stance_rows = 0;
    for (int leg = 0; leg < 4; ++leg) {
      if (trust_[leg] < options_.min_trust) continue;
      const LegKinematics& k = legs_[leg];
      const LegWorld lw = LegInWorld(R_WT_, w_T_, k.r_T, k.rdot_T, k.w_calf_T, options_.foot_radius);
      bool rejected = false;
      for (int c = 0; c < 3; ++c) {
        bool row_rejected = false;
        const double nis = ScalarUpdate(kV + c, -1, lw.v_base(c), rv / trust_[leg], true, &row_rejected);
        nis_sum += nis;
        ++nis_rows;
        rejected = rejected || row_rejected;
        fused_stance_rows += row_rejected ? 0 : 1;
      }
      if (rejected) ++counters_.rejected_measurements;
    }
    // Foot positions relative to the base, every leg: p_Fi − p = R FK_i(q).
    for (int leg = 0; leg < 4; ++leg) {
      const Eigen::Vector3d r_W = R_WT_ * legs_[leg].r_T;
      bool unused = false;
      for (int c = 0; c < 3; ++c) ScalarUpdate(FootIndex(leg, c), kP + c, r_W(c), rp, false, &unused);
    }
    // Stance foot heights: p_Fi,z = h_i + ρ.
    for (int leg = 0; leg < 4; ++leg) {
      if (trust_[leg] < options_.min_trust) continue;
      bool unused = false;
      ScalarUpdate(FootIndex(leg, 2), -1, h[leg] + options_.foot_radius, rh / trust_[leg], false, &unused);
      ++fused_stance_rows;
    }
    P_ = 0.5 * (P_ + P_.transpose()).eval();

    if (nis_rows > 0) {
      const double alpha = std::min(1.0, dt / options_.nis_time_constant);
      nis_average_ += alpha * (nis_sum / nis_rows - nis_average_);
    }
    const bool diverged = !x_.allFinite() || !P_.allFinite() ||
                          x_.segment<3>(kV).norm() > options_.max_speed ||
                          nis_average_ > options_.divergence_nis;
    if (diverged) {
      ++counters_.divergences;
      Initialize(x_.segment<2>(kP).allFinite() ? Eigen::Vector2d(x_.segment<2>(kP)) : reset_xy_);
      status = EstimatorStatus::kDiverged;
    } else if (fused_stance_rows == 0) {
      ++counters_.predict_only;
      status = EstimatorStatus::kPredictOnly;
    }
  }
  PublishEstimate();
  return last_status_ = status;
}

void Estimator::PublishEstimate() noexcept {
  BaseStateEstimate& e = estimate_;
  e.valid = true;
  e.p_WT_W = x_.segment<3>(kP);
  e.v_WT_W = x_.segment<3>(kV);
  e.quat_WT = quat_WT_;
  e.R_WT = R_WT_;
  e.rpy = model::EulerZYX<double>(R_WT_);
  e.w_WT_T = w_T_;
  e.w_WT_W = R_WT_ * w_T_;
  double h_sum = 0.0;
  int h_n = 0;
  for (int leg = 0; leg < 4; ++leg) {
    e.p_WFoot_W[leg] = x_.segment<3>(FootIndex(leg, 0));
    e.contact_trust[leg] = trust_[leg];
    e.contact[leg] = trust_[leg] >= 0.5;
    if (trust_[leg] > 0.0) {
      h_sum += options_.height_reference == FootHeightReference::kFlatGround ? options_.ground_height
                                                                             : touchdown_height_[leg];
      ++h_n;
    }
  }
  e.ground_height =
      h_n > 0 ? h_sum / h_n
              : (options_.height_reference == FootHeightReference::kFlatGround ? options_.ground_height
                                                                               : terrain_height_);
  e.covariance_diagonal = P_.diagonal();
}

void Estimator::FillBaseCoordinates(Eigen::Ref<Eigen::VectorXd> q,
                                    Eigen::Ref<Eigen::VectorXd> v) const noexcept {
  q.head<3>() = estimate_.p_WT_W;
  q(3) = estimate_.quat_WT.w();
  q(4) = estimate_.quat_WT.x();
  q(5) = estimate_.quat_WT.y();
  q(6) = estimate_.quat_WT.z();
  v.head<3>() = estimate_.v_WT_W;
  v.segment<3>(3) = estimate_.w_WT_T;
}

void Estimator::FillMessage(EstimatorStatus status, int64_t sample_stamp_ns,
                            ipc::BaseEstimate* out) const noexcept {
  const BaseStateEstimate& e = estimate_;
  out->status = static_cast<uint32_t>(status);
  out->contact_bits = 0;
  for (int i = 0; i < 3; ++i) {
    out->position[i] = e.p_WT_W(i);
    out->rpy[i] = e.rpy(i);
    out->linear_velocity[i] = e.v_WT_W(i);
    out->angular_velocity_world[i] = e.w_WT_W(i);
    out->angular_velocity_body[i] = e.w_WT_T(i);
  }
  out->quat[0] = e.quat_WT.w();
  out->quat[1] = e.quat_WT.x();
  out->quat[2] = e.quat_WT.y();
  out->quat[3] = e.quat_WT.z();
  for (int leg = 0; leg < 4; ++leg) {
    for (int c = 0; c < 3; ++c) out->foot_position[3 * leg + c] = e.p_WFoot_W[leg](c);
    out->contact_trust[leg] = static_cast<float>(e.contact_trust[leg]);
    if (e.contact[leg]) out->contact_bits |= 1u << leg;
  }
  for (int i = 0; i < kEstimatorStates; ++i)
    out->covariance_diagonal[i] = static_cast<float>(e.covariance_diagonal(i));
  out->resets = static_cast<uint32_t>(counters_.invalid_inputs + counters_.divergences);
  out->rejected_measurements = static_cast<uint32_t>(counters_.rejected_measurements);
  out->update_count = counters_.updates;
  out->sample_stamp_ns = sample_stamp_ns;
}

}  // namespace locomanip::wbc
