// TeleopCommand: what every teleop source produces each cycle — the fields of ipc::Reference without the
// header — and its conversion to the message. The defaults are mpc::NmpcReference's
// (mpc/include/locomanip/mpc/front_end.hpp: stand in place at 0.30 m with the arm in its carry pose
// (0, 3.8, 5.6, 0)); they are repeated here rather than included so that the teleop does not link the NMPC.
// The gripper defaults to open.
#pragma once

#include <cmath>

#include "ipc/messages/plan.hpp"

namespace locomanip::teleop {

struct TeleopCommand {
  double velocity[2] = {0.0, 0.0};         // m/s, heading frame: x forward, y left
  double yaw_rate = 0.0;                   // rad/s, counter-clockwise seen from above
  double height = 0.30;                    // CoM height above the ground, m
  double pitch = 0.0;                      // rad (positive: nose down, rotation about y left)
  double arm_q[4] = {0.0, 3.8, 5.6, 0.0};  // rad
  double gripper = 0.0;                    // [0, 1], 0 open, 1 closed
  bool estop = false;  // the operator's e-stop button: the teleop engages the stack's latch
};

// Zero velocity, yaw rate and pitch; keeps height, arm and gripper, so that losing an input stops the base
// without also moving the arm (an arm jump is as unwelcome as a base that keeps walking).
inline void StopBase(TeleopCommand* c) noexcept {
  c->velocity[0] = c->velocity[1] = 0.0;
  c->yaw_rate = 0.0;
  c->pitch = 0.0;
}

inline bool IsFinite(const TeleopCommand& c) noexcept {
  bool ok = std::isfinite(c.velocity[0]) && std::isfinite(c.velocity[1]) && std::isfinite(c.yaw_rate) &&
            std::isfinite(c.height) && std::isfinite(c.pitch) && std::isfinite(c.gripper);
  for (double q : c.arm_q) ok = ok && std::isfinite(q);
  return ok;
}

// Fills everything but the header (LatestWriter::Publish stamps it).
inline void FillReference(const TeleopCommand& c, ipc::Reference* r) noexcept {
  r->velocity[0] = c.velocity[0];
  r->velocity[1] = c.velocity[1];
  r->yaw_rate = c.yaw_rate;
  r->height = c.height;
  r->pitch = c.pitch;
  for (int j = 0; j < 4; ++j) r->arm_q[j] = c.arm_q[j];
  r->gripper = c.gripper;
}

}  // namespace locomanip::teleop
