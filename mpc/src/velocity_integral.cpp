#include "locomanip/mpc/velocity_integral.hpp"

#include <algorithm>
#include <cmath>

namespace locomanip::mpc {

const Eigen::Vector2d& VelocityIntegral::Update(double time, const Eigen::Vector2d& v_command,
                                                const Eigen::Vector2d& v_measured) noexcept {
  if (!enabled()) return b_;
  const double dt = time - last_time_;
  const bool step_ok = have_time_ && dt > 0.0 && dt <= kMaxGapSeconds;
  last_time_ = time;
  have_time_ = true;
  const Eigen::Vector2d e = v_command - v_measured;
  if (!step_ok || !e.allFinite()) return b_;
  Eigen::Vector2d b = b_ + dt * p_.gain * e;
  if (p_.leak_time > 0.0) b -= (dt / p_.leak_time) * b_;
  const double bound = std::min(p_.limit, p_.standing_limit + p_.command_ratio * v_command.norm());
  const double n = b.norm();
  if (n > bound) b *= bound / n;  // n > bound ≥ 0
  b_ = b;
  return b_;
}

}  // namespace locomanip::mpc
