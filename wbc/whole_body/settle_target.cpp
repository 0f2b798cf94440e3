#include "wbc/whole_body/settle_target.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace locomanip::wbc {

SettleTarget::SettleTarget(const mpc::GaitSchedule& gait, double total_mass, double gravity,
                           const SettleConfig& config)
    : gait_(gait), mass_(total_mass), gravity_(gravity), config_(config) {
  if (!(config.time_constant_s > 0.0) || !std::isfinite(config.time_constant_s)) {
    throw std::invalid_argument("SettleConfig::time_constant_s must be finite and > 0, got " +
                                std::to_string(config.time_constant_s));
  }
  const double weight = total_mass * gravity;
  if (!(weight > 0.0) || !std::isfinite(weight)) {
    throw std::invalid_argument("SettleTarget: the robot's weight must be finite and > 0, got " +
                                std::to_string(weight) + " N");
  }
  for (const double k : {config.com_kp, config.com_kd, config.rot_kp, config.rot_kd}) {
    if (!(k >= 0.0) || !std::isfinite(k))
      throw std::invalid_argument("SettleConfig: every gain must be finite and >= 0, got " +
                                  std::to_string(k));
  }
}

void SettleTarget::Start(double t0, const PlanSample& from, const mpc::ContactMask& stance_at_t0,
                         const SettleMeasurement& now) noexcept {
  t0_ = t0;
  from_ = from;
  com0_ = now.com;
  for (int l = 0; l < 4; ++l) {
    const auto L = static_cast<std::size_t>(l);
    // A foot in swing lands when its schedule says; a schedule with no touchdown (never) keeps it in the air,
    // and the settle then never completes: the mode machine's other exits still apply.
    touchdown_[L] = stance_at_t0[L] ? -std::numeric_limits<double>::infinity() : gait_.NextSwitch(l, t0);
  }
}

mpc::ContactMask SettleTarget::StanceAt(double t) const noexcept {
  mpc::ContactMask m{};
  for (std::size_t l = 0; l < 4; ++l) m[l] = t >= touchdown_[l];
  return m;
}

bool SettleTarget::AllStance(double t) const noexcept {
  const mpc::ContactMask m = StanceAt(t);
  return m[0] && m[1] && m[2] && m[3];
}

void SettleTarget::Sample(double t, const SettleMeasurement& now, PlanSample* out) const noexcept {
  const double tau = config_.time_constant_s;
  const double s = std::max(t - t0_, 0.0);
  const double decay = std::exp(-s / tau);
  const Eigen::Vector3d v0(from_.v.x(), from_.v.y(), 0.0);
  // The QP's own trunk targets (the SRB CoM point), and the same path for the whole robot's CoM.
  out->p = from_.p + v0 * tau * (1.0 - decay);
  out->p.z() = from_.p.z();
  out->v = v0 * decay;
  out->a = -v0 / tau * decay;
  out->theta = Eigen::Vector3d(0.0, 0.0, from_.theta.z());
  out->omega.setZero();
  out->omega_dot.setZero();
  const Eigen::Vector3d c_ref = com0_ + v0 * tau * (1.0 - decay);

  // The wrench about the measured CoM, then its least-norm split over the feet down.
  const Eigen::Vector3d force =
      mass_ * (Eigen::Vector3d(0.0, 0.0, gravity_) + out->a + config_.com_kp * (c_ref - now.com) +
               config_.com_kd * (out->v - now.com_velocity));
  const Eigen::Matrix3d R_ref =
      Eigen::AngleAxisd(from_.theta.z(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::AngleAxisd error(R_ref * now.rotation.transpose());  // world-frame rotation from R to R_ref
  const Eigen::Vector3d torque = config_.rot_kp * error.angle() * error.axis() - config_.rot_kd * now.omega;
  Eigen::Matrix<double, 6, 1> wrench;
  wrench << force, torque;
  Eigen::Matrix<double, 6, 12> A = Eigen::Matrix<double, 6, 12>::Zero();
  const mpc::ContactMask down = StanceAt(t);
  out->contact = 0;
  for (std::size_t l = 0; l < 4; ++l) {
    if (!down[l]) continue;
    out->contact = static_cast<uint8_t>(out->contact | (1u << l));
    const Eigen::Vector3d r = now.feet[l] - now.com;
    A.block<3, 3>(0, 3 * static_cast<int>(l)).setIdentity();
    A.block<3, 3>(3, 3 * static_cast<int>(l)) << 0.0, -r.z(), r.y(), r.z(), 0.0, -r.x(), -r.y(), r.x(), 0.0;
  }
  // λ regularises the moment a line contact (a diagonal pair) cannot produce: that part is simply not
  // delivered.
  const Eigen::Matrix<double, 6, 6> AAt = A * A.transpose() + 1e-3 * Eigen::Matrix<double, 6, 6>::Identity();
  const Eigen::Matrix<double, 12, 1> f = A.transpose() * AAt.ldlt().solve(wrench);
  for (std::size_t l = 0; l < 4; ++l) {
    out->force[l] =
        down[l] ? Eigen::Vector3d(f.segment<3>(3 * static_cast<int>(l))) : Eigen::Vector3d::Zero();
    out->force[l].z() = std::max(out->force[l].z(), 0.0);  // feet push, never pull
  }
  out->tau_arm = from_.tau_arm;
  out->q_arm = from_.q_arm;
  out->qd_arm.setZero();
  out->age_s = s;
  out->beyond_horizon = false;
}

}  // namespace locomanip::wbc
