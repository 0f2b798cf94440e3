#include "wbc/whole_body/settle_target.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace locomanip::wbc {

SettleTarget::SettleTarget(const mpc::GaitSchedule& gait, double total_mass, double gravity,
                           const SettleConfig& config)
    : gait_(gait), weight_(total_mass * gravity), tau_(config.time_constant_s) {
  if (!(config.time_constant_s > 0.0) || !std::isfinite(config.time_constant_s)) {
    throw std::invalid_argument("SettleConfig::time_constant_s must be finite and > 0, got " +
                                std::to_string(config.time_constant_s));
  }
  if (!(weight_ > 0.0) || !std::isfinite(weight_)) {
    throw std::invalid_argument("SettleTarget: the robot's weight must be finite and > 0, got " +
                                std::to_string(weight_) + " N");
  }
}

void SettleTarget::Start(double t0, const PlanSample& from, const mpc::ContactMask& stance_at_t0) noexcept {
  t0_ = t0;
  from_ = from;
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

void SettleTarget::Sample(double t, PlanSample* out) const noexcept {
  const double s = std::max(t - t0_, 0.0);
  const double decay = std::exp(-s / tau_);
  const Eigen::Vector3d v0(from_.v.x(), from_.v.y(), 0.0);
  out->p = from_.p + v0 * tau_ * (1.0 - decay);
  out->p.z() = from_.p.z();
  out->v = v0 * decay;
  out->a = -v0 / tau_ * decay;
  out->theta = Eigen::Vector3d(0.0, 0.0, from_.theta.z());
  out->omega.setZero();
  out->omega_dot.setZero();
  const mpc::ContactMask down = StanceAt(t);
  int n = 0;
  for (std::size_t l = 0; l < 4; ++l) n += down[l] ? 1 : 0;
  out->contact = 0;
  for (std::size_t l = 0; l < 4; ++l) {
    out->force[l] = down[l] && n > 0 ? Eigen::Vector3d(0.0, 0.0, weight_ / n) : Eigen::Vector3d::Zero();
    if (down[l]) out->contact = static_cast<uint8_t>(out->contact | (1u << l));
  }
  out->tau_arm = from_.tau_arm;
  out->q_arm = from_.q_arm;
  out->qd_arm.setZero();
  out->age_s = s;
  out->beyond_horizon = false;
}

}  // namespace locomanip::wbc
