// Late lift-off: contact feedback on the schedule's swing onsets (opt-in, locomanip-wbc
// --late-lift-off-force).
//
// The WBC follows the gait schedule, so a foot whose swing has begun is in the air for the QP: it gets no
// contact force and its swing task pulls it up. When the trunk leans on that leg (seen on the block terrains:
// a hind foot that slid off a block's edge, the trunk 6 cm low), the swing task cannot lift it, the foot
// stays on the ground carrying load, and the QP distributes the stance forces as if it were not there
// (tools/bench/README.md, "the decomposition's one failure"). This rule keeps such a foot a stance foot while
// its measured force (LowState.foot_force) stays above a threshold, for at most a fraction of its swing; once
// it unloads, or the fraction is up, it swings for the rest of the schedule's swing time (the swing planner
// starts its curve where the foot is, then). Only the swing's onset is delayed: a foot that has swung for one
// cycle is not held again before its next stance.
//
// RT class: header-only, noexcept, allocation-free.
#pragma once

#include <array>
#include <cstdint>

#include "locomanip/mpc/gait.hpp"

namespace locomanip::wbc {

struct LateLiftOffConfig {
  // Foot force (LowState units; the simulator's are N) above which a foot is held; 0: off.
  double force_threshold = 0.0;
  double max_swing_fraction = 0.5;  // a foot is held for at most this fraction of its swing time
};

class LateLiftOff {
 public:
  LateLiftOff() = default;
  explicit LateLiftOff(const LateLiftOffConfig& c) noexcept : config_(c) {}

  bool enabled() const noexcept { return config_.force_threshold > 0.0; }

  // Turns the scheduled swing feet that still carry load back into stance feet in *stance (the schedule's
  // mask at t). foot_force: LowState's, per leg.
  void Apply(double t, const mpc::GaitSchedule& schedule, const int16_t (&foot_force)[4],
             mpc::ContactMask* stance) noexcept {
    if (!enabled()) return;
    const double swing_time = schedule.stance_duration();  // trot: a pair swings while the other stands
    for (int l = 0; l < 4; ++l) {
      const std::size_t i = static_cast<std::size_t>(l);
      if ((*stance)[i]) {
        holding_[i] = released_[i] = false;
        continue;
      }
      const double touchdown = schedule.NextSwitch(l, t);
      const double elapsed = t - (touchdown - swing_time);
      const bool hold = !released_[i] && elapsed < config_.max_swing_fraction * swing_time &&
                        foot_force[l] > config_.force_threshold;
      if (hold) {
        if (!holding_[i]) ++holds_;
        holding_[i] = true;
        (*stance)[i] = true;
      } else {
        released_[i] = true;  // swinging now: not held again before its next stance
        holding_[i] = false;
      }
    }
  }

  // Swing onsets delayed so far (locomanip-wbc prints it at exit; the health record's eight counters are
  // full).
  uint64_t holds() const noexcept { return holds_; }
  void Reset() noexcept { holding_ = released_ = {false, false, false, false}; }

 private:
  LateLiftOffConfig config_;
  std::array<bool, 4> holding_{}, released_{};
  uint64_t holds_ = 0;
};

}  // namespace locomanip::wbc
