// Publishes a process's ProcessHealth record on "health.<name>". The periodic loop feeds it every cycle
// (heartbeat, timing); the process's own code sets its input ages and counters. All @realtime after construction.
#pragma once

#include <cstdint>
#include <string>

#include "daemon/runtime/cycle_stats.hpp"
#include "daemon/runtime/timing_record.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/messages/system.hpp"

namespace locomanip::runtime {

class HealthPublisher {
 public:
  HealthPublisher(const std::string& stack, const std::string& name, int64_t period_ns);

  // Declares input `index` (< kMaxHealthInputs) by name; setup only.
  void DeclareInput(int index, const std::string& channel);
  void DeclareCounter(int index, const std::string& name);

  void SetInput(int index, ipc::Freshness freshness, int64_t age_ns) noexcept;
  void SetCounter(int index, uint64_t value) noexcept;
  void SetState(ipc::ProcessState state) noexcept { record_.state = state; }
  void SetFault(uint32_t code, const char* text) noexcept;
  // Ends a fault set with SetFault: code 0 and state running again (the status text is the caller's to set).
  void ClearFault() noexcept {
    record_.fault_code = 0;
    if (record_.state == ipc::ProcessState::kFaulted) record_.state = ipc::ProcessState::kRunning;
  }
  void SetStatusText(const char* text) noexcept { ipc::CopyText(record_.status_text, text); }

  // Called by PeriodicLoop once per cycle, inside the cycle.
  void Beat() noexcept { ++record_.heartbeat; }
  // Publishes the record (timing summary included) if `publish_period_ns` has passed since the last one.
  void MaybePublish(int64_t now_ns, CycleStats& exec, CycleStats& late, uint64_t cycles, uint64_t skipped,
                    uint64_t overruns) noexcept;
  // Publishes now (state changes, shutdown).
  void PublishNow(int64_t now_ns) noexcept;

  const ipc::ProcessHealth& record() const noexcept { return record_; }

  // The whole-run timing record PeriodicLoop also feeds, if one is attached (ProcessContext does, for
  // `locomanip bench rt`); nullptr otherwise. Not owned.
  void AttachTiming(TimingRecord* timing) noexcept { timing_ = timing; }
  TimingRecord* timing() const noexcept { return timing_; }

 private:
  ipc::LatestWriter<ipc::ProcessHealth> writer_;
  ipc::ProcessHealth record_{};
  int64_t publish_period_ns_ = 100'000'000;
  int64_t last_publish_ns_ = INT64_MIN;
  int64_t window_start_ns_ = INT64_MIN;
  uint64_t window_start_cycles_ = 0;
  TimingRecord* timing_ = nullptr;
};

}  // namespace locomanip::runtime
