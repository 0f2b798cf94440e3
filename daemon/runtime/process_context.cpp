#include "daemon/runtime/process_context.hpp"

#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "daemon/runtime/lockstep_clock.hpp"
#include "daemon/runtime/signals.hpp"
#include "ipc/segment.hpp"

namespace locomanip::runtime {

void AddProcessOptions(CLI::App& app, ProcessOptions& o, const std::string& default_name, double default_rate_hz) {
  o.stack = ipc::DefaultStackName();
  o.name = default_name;
  o.rate_hz = default_rate_hz;
  app.add_option("--stack", o.stack, "shared-memory namespace of the stack (env LOCOMANIP_STACK)");
  app.add_option("--name", o.name, "process name (health record, logs)");
  app.add_option("--clock", o.clock, "wall | lockstep")->check(CLI::IsMember({"wall", "lockstep"}));
  app.add_option("--rate", o.rate_hz, "loop rate, Hz")->check(CLI::PositiveNumber);
  app.add_option("--rank", o.rank, "lockstep rank 0..7 (order of cycles due at the same instant)")
      ->check(CLI::Range(0, 7));
  app.add_option("--rt-fifo", o.rt_fifo, "SCHED_FIFO priority (0: none)")->check(CLI::Range(0, 99));
  app.add_option("--rt-cpus", o.rt_cpus, "CPU affinity, e.g. 1 or 0,1");
  app.add_flag("--rt-lock-memory", o.rt_lock_memory, "mlockall");
  app.add_flag("--rt-strict", o.rt_strict, "refuse to start if a real-time setting cannot be applied");
  app.add_option("--lockstep-participants", o.lockstep_participants,
                 "clock master: participants to wait for before advancing time");
  app.add_option("--lockstep-evict-after", o.lockstep_evict_after_s,
                 "clock master: evict a participant stalled this long (wall s)");
  app.add_flag("--lockstep-start-when-armed", o.lockstep_start_when_armed,
               "clock master: keep time at 0 until the supervisor reports ARMED or RUNNING (deterministic start)");
  app.add_option("--lockstep-stop-at", o.lockstep_stop_at_s,
                 "clock master: stop advancing simulated time at this many seconds and idle until SIGTERM");
  app.add_option(
         "--max-clock-skew-ms", o.max_clock_skew_ms,
         "a message stamped further ahead of this process's clock is not fresh (clock steps, mixed clocks)")
      ->check(CLI::Range(0.0, 10000.0));
  // The deployment check (`locomanip check`, tools/check/process_args_check.hpp) starts every process of a
  // deployment with its full command line and this flag: a misspelt option or a bad value is then found
  // before the robot is powered, not at start-up. It runs after the whole command line parsed and validated,
  // and before the process opens anything (no shared memory, no real-time settings, no files).
  app.add_option("--timing-report", o.timing_report,
                 "write the whole-run timing (wake-up, cycle time, misses) to this JSON file at exit "
                 "(default: $LOCOMANIP_TIMING_DIR/<name>.json when that is set)");
  app.add_flag("--check-args", o.check_args,
               "parse and validate the command line, print \"arguments ok\" and exit 0");
  app.final_callback([&app, &o]() {
    if (!o.check_args) return;
    std::printf("%s: arguments ok\n", app.get_name().empty() ? "process" : app.get_name().c_str());
    std::exit(0);
  });
}

ProcessContext::ProcessContext(const ProcessOptions& options, bool participate_in_lockstep) : options_(options) {
  SetLogProcessName(options_.name);
  InstallStopSignalHandlers();
  if (options_.rate_hz <= 0) throw std::runtime_error("--rate must be positive");
  period_ns_ = static_cast<int64_t>(1e9 / options_.rate_hz + 0.5);
  ipc::SetMaxClockSkewNs(static_cast<int64_t>(options_.max_clock_skew_ms * 1e6 + 0.5));

  RtSettings rt;
  rt.strict = options_.rt_strict;
  rt.lock_memory = options_.rt_lock_memory;
  rt.fifo_priority = options_.rt_fifo;
  std::stringstream cpus(options_.rt_cpus);
  for (std::string c; std::getline(cpus, c, ',');) {
    if (!c.empty()) rt.cpus.push_back(std::stoi(c));
  }
  for (const auto& r : ApplyRealtime(rt)) {
    if (r.ok) continue;
    if (rt.strict)
      throw std::runtime_error("real-time setting " + r.setting + " could not be applied: " + r.message +
                               " (--rt-strict: refusing to start)");
    Log(ipc::LogLevel::kWarn, "real-time setting %s not applied, continuing: %s", r.setting.c_str(),
        r.message.c_str());
  }
  if (lockstep() && participate_in_lockstep) {
    clock_ = std::make_unique<LockstepClock>(options_.stack, options_.name, period_ns_, options_.rank);
  } else if (lockstep()) {
    clock_ = nullptr;  // the master's caller provides time; health stamps use the master's Now()
  } else {
    clock_ = std::make_unique<WallClock>();
  }
  health_ = std::make_unique<HealthPublisher>(options_.stack, options_.name, period_ns_);
  rtlog_ = std::make_unique<RtLogger>(options_.stack, options_.name);
  if (options_.timing_report.empty()) {
    const char* dir = std::getenv("LOCOMANIP_TIMING_DIR");
    if (dir != nullptr && dir[0] != '\0')
      options_.timing_report = std::string(dir) + "/" + options_.name + ".json";
  }
  if (!options_.timing_report.empty()) {
    timing_ = std::make_unique<TimingRecord>();  // value-initialised: every page touched before the loop runs
    health_->AttachTiming(timing_.get());
  }
}

ProcessContext::~ProcessContext() {
  if (!timing_) return;
  health_->AttachTiming(nullptr);
  try {
    WriteTimingReport(*timing_, options_.name, static_cast<double>(period_ns_) * 1e-3,
                      options_.timing_report);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", options_.name.c_str(), e.what());
  }
}

void ProcessContext::Ready() {
  health_->SetState(ipc::ProcessState::kRunning);
  health_->PublishNow(clock_ ? clock_->Now() : MonotonicNowNs());
}

}  // namespace locomanip::runtime
