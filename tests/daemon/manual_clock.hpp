// A clock whose time the test controls, for the loops of daemon/runtime: WaitUntil jumps to the due time, and
// a test (a body, a scripted wait) adds "execution time" by moving `now`.
#pragma once

#include <cstdint>

#include "daemon/runtime/clock.hpp"

namespace locomanip::test {

class ManualClock final : public runtime::Clock {
 public:
  int64_t Now() const noexcept override { return now; }
  runtime::WaitStatus WaitUntil(int64_t t) noexcept override {
    if (t > now) now = t;
    return runtime::WaitStatus::kOk;
  }
  bool simulated() const noexcept override { return true; }
  int64_t now = 0;
};

}  // namespace locomanip::test
