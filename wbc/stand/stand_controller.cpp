#include "wbc/stand/stand_controller.hpp"

#include <algorithm>
#include <cmath>

#include "locomanip/model/algorithms.hpp"

namespace locomanip::wbc {

namespace {
constexpr const char* kFeet[4] = {"FR_foot", "FL_foot", "RR_foot", "RL_foot"};
double Smoothstep(double x) noexcept {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}
double SmoothstepRate(double x) noexcept {  // d/dx
  return (x <= 0.0 || x >= 1.0) ? 0.0 : 6.0 * x * (1.0 - x);
}
}  // namespace

const char* ToString(StandPhase p) noexcept {
  switch (p) {
    case StandPhase::kWaiting: return "waiting";
    case StandPhase::kStandingUp: return "standing-up";
    case StandPhase::kStanding: return "standing";
    case StandPhase::kLyingDown: return "lying-down";
    case StandPhase::kLying: return "lying";
  }
  return "?";
}

StandController::StandController(const model::Model<double, 16>& robot, const StandConfig& config)
    : model_(robot), data_(model_), config_(config) {
  for (int i = 0; i < 4; ++i) foot_frames_[static_cast<std::size_t>(i)] = model_.FrameId(kFeet[i]);
  q_from_.setZero();
  q_to_.setZero();
  q_ref_.setZero();
  dq_ref_.setZero();
  q_full_ = model::Neutral<double, 16>();
}

void StandController::StartStandUp(int64_t now_ns, const ipc::Go2State& state) noexcept {
  for (int i = 0; i < 12; ++i) {
    q_from_(i) = state.q[i];
    q_to_(i) = config_.q_stand[static_cast<std::size_t>(i)];
  }
  phase_ = StandPhase::kStandingUp;
  phase_start_ns_ = now_ns;
}

void StandController::StartLieDown(int64_t now_ns) noexcept {
  q_from_ = q_ref_;
  for (int i = 0; i < 12; ++i) q_to_(i) = config_.q_lie[static_cast<std::size_t>(i)];
  phase_ = StandPhase::kLyingDown;
  phase_start_ns_ = now_ns;
}

void StandController::ComputeFeedforward(const ipc::Go2State& state, const float* arm_q) noexcept {
  // Trunk orientation from the IMU (w, x, y, z); position is irrelevant to gravity torques.
  q_full_.segment<3>(0).setZero();
  for (int k = 0; k < 4; ++k) q_full_(3 + k) = state.imu_quat[k];
  q_full_.segment<4>(3).normalize();
  for (int i = 0; i < 12; ++i) q_full_(7 + i) = state.q[i];
  for (int j = 0; j < 4; ++j)
    q_full_(19 + j) = arm_q ? static_cast<double>(arm_q[j]) : config_.arm_q_default[static_cast<std::size_t>(j)];
  model::ForwardKinematics(model_, data_, q_full_);
  model::ComputeGravity(model_, data_, q_full_);
  for (int f = 0; f < 4; ++f) {
    model::FramePointJacobian(model_, data_, foot_frames_[static_cast<std::size_t>(f)], J_foot_);
    A_base_.block<6, 3>(0, 3 * f) = J_foot_.block<3, 6>(0, 0).transpose();
    J_legs_.block<12, 3>(0, 3 * f) = J_foot_.block<3, 12>(0, 6).transpose();
  }
  // Minimum-norm f with A f = g_base:  f = Aᵀ (A Aᵀ)⁻¹ g_base.
  const Eigen::Matrix<double, 6, 6> AAt = A_base_ * A_base_.transpose();
  const Eigen::Matrix<double, 6, 1> y = AAt.ldlt().solve(data_.gravity.head<6>());
  forces_ = A_base_.transpose() * y;
  tau_ff_ = data_.gravity.segment<12>(6) - J_legs_ * forces_;
}

void StandController::Step(int64_t now_ns, const ipc::Go2State& state, const float* arm_q,
                           ipc::Go2Command* out) noexcept {
  double blend = 0.0;  // share of the static load carried by the legs
  if (phase_ == StandPhase::kWaiting) {
    for (int i = 0; i < 12; ++i) q_ref_(i) = state.q[i];
    dq_ref_.setZero();
  } else {
    const bool up = phase_ == StandPhase::kStandingUp || phase_ == StandPhase::kStanding;
    const double T = up ? config_.stand_up_s : config_.lie_down_s;
    const double x = static_cast<double>(now_ns - phase_start_ns_) * 1e-9 / T;
    const double s = Smoothstep(x);
    q_ref_ = q_from_ + s * (q_to_ - q_from_);
    dq_ref_ = (SmoothstepRate(x) / T) * (q_to_ - q_from_);
    if (x >= 1.0) {
      if (phase_ == StandPhase::kStandingUp) phase_ = StandPhase::kStanding;
      if (phase_ == StandPhase::kLyingDown) phase_ = StandPhase::kLying;
    }
    blend = up ? s : 1.0 - s;
  }
  if (config_.feedforward && blend > 0.0) {
    ComputeFeedforward(state, arm_q);
  } else {
    tau_ff_.setZero();
  }
  out->mode = phase_ == StandPhase::kWaiting ? ipc::LegCommandMode::kDamping : ipc::LegCommandMode::kActive;
  out->source = 1;
  for (int i = 0; i < 12; ++i) {
    out->q[i] = static_cast<float>(q_ref_(i));
    out->dq[i] = static_cast<float>(dq_ref_(i));
    out->kp[i] = static_cast<float>(config_.kp);
    out->kd[i] = static_cast<float>(config_.kd);
    out->tau[i] = static_cast<float>(blend * tau_ff_(i));
  }
  out->state_stamp_ns = state.header.stamp_ns;  // what the command answers (the driver's end-to-end latency)
}

}  // namespace locomanip::wbc
