// The Go2 driver's end-to-end latency: from a LowState's arrival to the LowCmd that answers it, through the
// chain driver (go2.state) → estimator (estimate) → controller (go2.command) → driver (rt/lowcmd). Measured
// for `locomanip bench rt` into the process's timing record (daemon/runtime/timing_record.hpp):
//   lowstate_age_at_take_us  the sample's age when the driver took it: this host's CLOCK_REALTIME − the DDS
//                            source timestamp. Only meaningful when the writer shares this host's clock (the
//                            simulator); on the robot the Go2's clock is its own, and this reads as garbage.
//   end_to_end_us            age at take + (LowCmd write − take), for the state the command's base estimate
//   was
//                            computed from (Go2Command::estimate_sample_stamp_ns): the chain through the
//                            estimator. Counted once per answered state, at its first LowCmd.
//   state_to_command_us      LowCmd write − take of the go2.state the controller read directly (joint
//   feedback).
// The take time of a state is its go2.state stamp (the driver publishes at its cycle's time). The age at take
// of each of the last kRemembered states is kept to add it to the end-to-end figure.
//
// RT class: every call is @realtime (no allocation); without a timing record every call is a no-op.
#pragma once

#include <time.h>

#include <array>
#include <cstdint>

#include "daemon/runtime/timing_record.hpp"
#include "ipc/messages/robot.hpp"

namespace locomanip::go2 {

// This host's CLOCK_REALTIME, ns: the clock of DDS source timestamps. @realtime (vDSO).
inline int64_t RealtimeNowNs() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

class AnswerLatency {
 public:
  static constexpr int kRemembered =
      64;  // 128 ms of takes at 500 Hz: longer than any chain that still counts

  explicit AnswerLatency(runtime::TimingRecord* timing) : timing_(timing) {
    if (!timing_) return;
    age_at_take_ = &timing_->DeclareExtra(0, "lowstate_age_at_take_us");
    end_to_end_ = &timing_->DeclareExtra(1, "end_to_end_us");
    state_to_command_ = &timing_->DeclareExtra(2, "state_to_command_us");
  }

  // A LowState was taken and published as go2.state stamped `take_ns`; `age_ns` < 0 when not known.
  void OnStateTaken(int64_t take_ns, int64_t age_ns) noexcept {
    if (!timing_) return;
    Taken& t = taken_[static_cast<std::size_t>(next_++ % kRemembered)];
    t.take_ns = take_ns;
    t.age_ns = age_ns;
    if (age_ns >= 0) age_at_take_->Add(static_cast<double>(age_ns) * 1e-3);
  }

  // The driver wrote `command` (a controller's, passed by the gate) to rt/lowcmd at `write_ns` (same clock as
  // the stamps).
  void OnCommandWritten(int64_t write_ns, const ipc::Go2Command& command) noexcept {
    if (!timing_) return;
    if (command.estimate_sample_stamp_ns > 0 && command.estimate_sample_stamp_ns != last_estimate_stamp_) {
      last_estimate_stamp_ = command.estimate_sample_stamp_ns;
      const int64_t age = AgeAtTake(command.estimate_sample_stamp_ns);
      if (age >= 0)
        end_to_end_->Add(static_cast<double>(write_ns - command.estimate_sample_stamp_ns + age) * 1e-3);
    }
    if (command.state_stamp_ns > 0 && command.state_stamp_ns != last_state_stamp_) {
      last_state_stamp_ = command.state_stamp_ns;
      state_to_command_->Add(static_cast<double>(write_ns - command.state_stamp_ns) * 1e-3);
    }
  }

 private:
  struct Taken {
    int64_t take_ns = -1;
    int64_t age_ns = -1;
  };
  // The age at take of the state taken at `take_ns`: 0 if it is remembered without one, −1 if forgotten.
  int64_t AgeAtTake(int64_t take_ns) const noexcept {
    for (const Taken& t : taken_)
      if (t.take_ns == take_ns) return t.age_ns >= 0 ? t.age_ns : 0;
    return -1;
  }

  runtime::TimingRecord* timing_;
  runtime::LatencyHistogram* age_at_take_ = nullptr;
  runtime::LatencyHistogram* end_to_end_ = nullptr;
  runtime::LatencyHistogram* state_to_command_ = nullptr;
  std::array<Taken, kRemembered> taken_{};
  uint64_t next_ = 0;
  int64_t last_estimate_stamp_ = 0;
  int64_t last_state_stamp_ = 0;
};

}  // namespace locomanip::go2
