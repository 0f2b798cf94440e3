// Stick shaping shared by the joystick and the Go2 remote: a deadband that is continuous at its edge.
#pragma once

#include <cmath>

namespace locomanip::teleop {

// x in [-1, 1] (clamped). |x| <= d reads 0; beyond, the remaining travel is rescaled to reach ±1 at full
// deflection, so a stick resting slightly off-centre commands nothing and the output has no jump at |x| = d.
inline double Deadband(double x, double d) noexcept {
  if (!(std::fabs(x) > d)) return 0.0;  // also NaN
  const double m = std::fmin(std::fabs(x), 1.0);
  return std::copysign((m - d) / (1.0 - d), x);
}

}  // namespace locomanip::teleop
