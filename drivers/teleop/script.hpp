// The scripted source: a keyframe trajectory loaded from YAML (config/teleop/*.yaml, format in
// config/teleop/README.md) and sampled every cycle.
//
//   keyframes:
//     - {t: 0, velocity: [0, 0]}
//     - {t: 3}                       # every unspecified field carries over from the previous keyframe
//     - {t: 5, velocity: [0.5, 0]}
//
// Semantics: each keyframe holds a complete TeleopCommand; a field the keyframe does not give is the previous
// keyframe's value (the first keyframe's defaults are TeleopCommand's, i.e. mpc::NmpcReference's). Between
// two keyframes every field is interpolated LINEARLY in time; before the first keyframe its values hold,
// after the last the last values hold forever. Times must not decrease; two keyframes at the same time make a
// step (the later one applies from that instant on).
#pragma once

#include <string>
#include <vector>

#include "config/loader/config_node.hpp"
#include "drivers/teleop/teleop_command.hpp"

namespace locomanip::teleop {

struct Keyframe {
  double t = 0.0;  // s since the teleop's first cycle
  TeleopCommand command;
};

class ScriptTrajectory {
 public:
  // Set-up: throws config::ConfigError naming file, line, key path, value and expectation.
  static ScriptTrajectory Load(const std::string& path);
  static ScriptTrajectory Parse(const config::ConfigNode& root);

  // The command at time t (s). @realtime: noexcept, no allocation (binary search over the keyframes).
  TeleopCommand Sample(double t) const noexcept;

  const std::vector<Keyframe>& keyframes() const noexcept { return frames_; }
  double duration() const noexcept { return frames_.back().t; }  // time of the last keyframe

 private:
  std::vector<Keyframe> frames_;  // at least one, times non-decreasing
};

}  // namespace locomanip::teleop
