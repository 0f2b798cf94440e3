// What every locomanip process sets up the same way: the standard command-line options the supervisor passes
// (--stack --name --clock --rate --rank --rt-*), signal handlers, real-time settings (strict: refuse to start on
// failure; otherwise warn), the clock (wall or lockstep), the health record and the real-time log ring.
#pragma once

#include <CLI/CLI.hpp>

#include <memory>
#include <string>

#include "daemon/runtime/clock.hpp"
#include "daemon/runtime/health_publisher.hpp"
#include "daemon/runtime/log.hpp"
#include "daemon/runtime/rt_setup.hpp"
#include "daemon/runtime/timing_record.hpp"
#include "ipc/latest_channel.hpp"

namespace locomanip::runtime {

struct ProcessOptions {
  std::string stack;
  std::string name;
  std::string clock = "wall";
  double rate_hz = 0;
  int rank = 0;
  int rt_fifo = 0;
  std::string rt_cpus;
  bool rt_lock_memory = false;
  bool rt_strict = false;
  int lockstep_participants = 0;     // clock masters: wait for this many participants before advancing time
  double lockstep_evict_after_s = 1.5;
  bool lockstep_start_when_armed = false;  // clock masters: start time only once the supervisor armed the stack
  double lockstep_stop_at_s = 0;           // clock masters: hold simulated time at this instant (0: never)
  // A stamp further ahead of this process's time is not fresh (ipc::MaxClockSkewNs, latest_channel.hpp).
  double max_clock_skew_ms = static_cast<double>(ipc::kDefaultMaxClockSkewNs) / 1e6;
  // --check-args: the command line is parsed and validated, then the process exits 0 before it opens anything
  // (AddProcessOptions installs the exit as CLI11's final callback).
  bool check_args = false;
  // --timing-report FILE: the whole-run timing record (timing_record.hpp) written here when the process ends.
  // Unset: LOCOMANIP_TIMING_DIR/<name>.json if that environment variable names a directory (`locomanip bench
  // rt` sets it for a whole stack), else none.
  std::string timing_report;
};

void AddProcessOptions(CLI::App& app, ProcessOptions& options, const std::string& default_name,
                       double default_rate_hz);

class ProcessContext {
 public:
  // Throws std::runtime_error (strict RT failure, bad option values) with a message naming the setting.
  // `participate_in_lockstep` = false for clock masters, which own time instead of following it.
  explicit ProcessContext(const ProcessOptions& options, bool participate_in_lockstep = true);
  ~ProcessContext();

  // Declares set-up finished: publishes the health record with state "running", which is what the supervisor waits
  // for before STANDBY (on the lockstep clock no cycle runs before time starts, so heartbeats cannot be used).
  void Ready();

  Clock& clock() { return *clock_; }
  HealthPublisher& health() { return *health_; }
  RtLogger& rtlog() { return *rtlog_; }
  int64_t period_ns() const { return period_ns_; }           // rounded, for records
  double exact_period_ns() const { return 1e9 / options_.rate_hz; }  // for PeriodicLoop
  const ProcessOptions& options() const { return options_; }
  const std::string& stack() const { return options_.stack; }
  bool lockstep() const { return options_.clock == "lockstep"; }
  // The whole-run timing record, when one is written at exit (--timing-report); nullptr otherwise. Processes
  // with latencies of their own declare them as its extras.
  TimingRecord* timing() { return timing_.get(); }

 private:
  ProcessOptions options_;
  int64_t period_ns_;
  std::unique_ptr<Clock> clock_;
  std::unique_ptr<HealthPublisher> health_;
  std::unique_ptr<RtLogger> rtlog_;
  std::unique_ptr<TimingRecord> timing_;  // when a report is wanted
};

}  // namespace locomanip::runtime
