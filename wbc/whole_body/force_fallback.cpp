#include "wbc/whole_body/force_fallback.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "locomanip/model/algorithms.hpp"

namespace locomanip::wbc {
namespace {
constexpr const char* kFeet[4] = {"FR_foot", "FL_foot", "RR_foot", "RL_foot"};
constexpr int kLegColumn = 6;  // v = (trunk 6, legs 12, arm 4)

// f clipped to the friction pyramid: no pull, and each tangential component within μ f_z.
Eigen::Vector3d ClipToPyramid(const Eigen::Vector3d& f, double mu) noexcept {
  const double fz = std::max(f.z(), 0.0);
  return Eigen::Vector3d(std::clamp(f.x(), -mu * fz, mu * fz), std::clamp(f.y(), -mu * fz, mu * fz), fz);
}
}  // namespace

ForceFallback::ForceFallback(const model::Model<double, 16>& robot, const ForceFallbackConfig& config)
    : model_(robot), data_(model_), config_(config) {
  if (!(config.swing_kp >= 0.0) || !(config.swing_kd >= 0.0))
    throw std::invalid_argument("ForceFallbackConfig: swing gains must be >= 0, got kp " +
                                std::to_string(config.swing_kp) + ", kd " + std::to_string(config.swing_kd));
  if (!(config.friction > 0.0 && config.friction < 2.0))
    throw std::invalid_argument("ForceFallbackConfig: friction must be in (0, 2), got " +
                                std::to_string(config.friction));
  for (int l = 0; l < 4; ++l) foot_frames_[static_cast<std::size_t>(l)] = model_.FrameId(kFeet[l]);
}

void ForceFallback::Compute(const WbcInput& in, Eigen::Matrix<double, 12, 1>* torque) noexcept {
  model::ForwardKinematics(model_, data_, in.q, in.v);
  model::NonLinearEffects(model_, data_, in.q, in.v);
  Eigen::Matrix<double, 12, 1> tau = data_.nle.segment<12>(kLegColumn);
  for (int l = 0; l < 4; ++l) {
    const auto L = static_cast<std::size_t>(l);
    model::FramePointJacobian(model_, data_, foot_frames_[L], J_foot_);
    const auto J_leg = J_foot_.block<3, 3>(0, kLegColumn + 3 * l);  // only leg ℓ's joints move foot ℓ
    if (in.stance[L]) {
      applied_[L] = ClipToPyramid(in.force[L], config_.friction);
      tau.segment<3>(3 * l) -= J_leg.transpose() * applied_[L];
    } else {
      applied_[L].setZero();
      const Eigen::Vector3d p = model::FramePosition(model_, data_, foot_frames_[L]);
      const Eigen::Vector3d pd = J_foot_ * in.v;
      const Eigen::Vector3d f =
          config_.swing_kp * (in.swing_position[L] - p) + config_.swing_kd * (in.swing_velocity[L] - pd);
      tau.segment<3>(3 * l) += J_leg.transpose() * f;
    }
  }
  for (int j = 0; j < 12; ++j) {
    const double limit = model_.effort[static_cast<std::size_t>(j)];
    tau(j) = std::clamp(tau(j), -limit, limit);
  }
  *torque = tau;
}

}  // namespace locomanip::wbc
