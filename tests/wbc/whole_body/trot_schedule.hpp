// The trot schedule the WBC's unit tests share: pairs of 0.2 s stances from start_time on (feet 0 and 3
// first).
#pragma once

#include "locomanip/mpc/gait.hpp"

namespace locomanip::wbc::test {

inline mpc::GaitSchedule Trot(double start_time) {
  mpc::GaitParameters p;
  p.type = mpc::GaitType::kTrot;
  p.step_time = 0.2;
  p.start_time = start_time;
  return mpc::GaitSchedule(p);
}

}  // namespace locomanip::wbc::test
