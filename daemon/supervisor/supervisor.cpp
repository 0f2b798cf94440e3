#include "daemon/supervisor/supervisor.hpp"

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "daemon/preflight/criticality.hpp"
#include "daemon/preflight/startup_checks.hpp"
#include "daemon/runtime/clock.hpp"
#include "daemon/runtime/health_publisher.hpp"
#include "daemon/runtime/lockstep_clock.hpp"
#include "daemon/runtime/log.hpp"
#include "daemon/runtime/periodic_loop.hpp"
#include "daemon/runtime/rt_setup.hpp"
#include "daemon/supervisor/process_command_line.hpp"
#include "locomanip/version.hpp"

namespace locomanip::daemon {

namespace {
int64_t Seconds(double s) { return static_cast<int64_t>(s * 1e9); }

std::string FormatMs(int64_t ns) {
  std::ostringstream os;
  os.precision(1);
  os << std::fixed << static_cast<double>(ns) / 1e6 << " ms";
  return os.str();
}
// The deployment's `fault_response` of a process: whether its fault leaves the leg chain working.
FaultResponse ResponseOf(const ProcessConfig& p) {
  return p.settle_on_fault ? FaultResponse::kSettle : FaultResponse::kDamp;
}

}  // namespace

Supervisor::Supervisor(DeploymentConfig config, std::string bin_dir)
    : config_(std::move(config)),
      bin_dir_(std::move(bin_dir)),
      safety_(SafetyOptions{config_.supervisor.auto_arm, Seconds(config_.supervisor.arm_to_run_s),
                            config_.supervisor.rearm_after_fault, Seconds(config_.supervisor.settle_s)}),
      processes_(config_.processes, bin_dir_,
                 [this](const ProcessConfig& p) { return StandardProcessArgs(config_, p); }) {
  const std::string& stack = config_.stack;
  // A live writer on any segment of this stack means another instance is running: refuse rather than fight it.
  for (const auto& channel : ipc::ListChannels(stack)) {
    auto peek = ipc::ChannelPeek::Open(stack, channel);
    if (peek && peek->WriterAlive() && peek->writer_pid() != ::getpid()) {
      throw std::runtime_error("stack '" + stack + "' is already running: pid " +
                               std::to_string(peek->writer_pid()) + " writes channel '" + channel +
                               "'. Stop it first (systemctl stop locomanip, or SIGTERM that supervisor).");
    }
  }
  const int reclaimed = ipc::ReclaimStaleSegments(stack);
  if (reclaimed > 0) LOCOMANIP_LOG_WARN("reclaimed %d stale shared-memory segments of stack '%s' (a previous run "
                                        "did not stop cleanly)", reclaimed, stack.c_str());

  for (const auto& r : runtime::ApplyRealtime(config_.supervisor.rt)) {
    if (r.ok) {
      LOCOMANIP_LOG_INFO("rt: %s: %s", r.setting.c_str(), r.message.c_str());
    } else if (config_.supervisor.rt.strict) {
      throw std::runtime_error("real-time setting " + r.setting + " could not be applied: " + r.message +
                               " (production deployment: refusing to start)");
    } else {
      LOCOMANIP_LOG_WARN("rt: %s not applied, continuing (simulation deployment): %s", r.setting.c_str(),
                         r.message.c_str());
    }
  }

  RunPreflight(true);

  status_writer_ = std::make_unique<ipc::LatestWriter<ipc::SupervisorStatus>>(stack, "supervisor.status");
  table_writer_ = std::make_unique<ipc::LatestWriter<ipc::SupervisedProcesses>>(stack, "supervisor.processes");
  requests_ = std::make_unique<ipc::Mailbox<ipc::OperatorRequest, ipc::OperatorReply>>(stack, "supervisor.requests");
  estop_ = std::make_unique<ipc::EStopLatch>(stack);
  estop_->ClaimOwnership();
  if (estop_->engaged())
    LOCOMANIP_LOG_WARN("the e-stop latch is engaged (%s): the stack stays damped until `locomanip clear`",
                       ipc::ToString(estop_->source()));
  for (const auto& p : config_.processes) {
    Watch w;
    w.health = std::make_unique<ipc::LatestReader<ipc::ProcessHealth>>(stack, "health." + p.name);
    w.channels.resize(p.channels.size());
    watches_.push_back(std::move(w));
  }
  BlackBoxContext bb;
  bb.stack = stack;
  bb.clock = ToString(config_.clock);
  bb.config_path = config_.source_path;
  if (!config_.source_path.empty()) {
    std::ifstream in(config_.source_path, std::ios::binary);
    std::ostringstream content;
    content << in.rdbuf();
    bb.config_content = content.str();
  }
  bb.variables = config_.variables;
  bb.supervisor_rate_hz = config_.supervisor.rate_hz;
  bb.version = kVersion;
  bb.git_revision = kGitRevision;
  black_box_ = std::make_unique<BlackBox>(config_.supervisor.black_box, std::move(bb));
}

Supervisor::~Supervisor() = default;

int64_t Supervisor::StackClockNow() const {
  if (config_.clock == ClockKind::kWall) return runtime::MonotonicNowNs();
  int64_t now = 0;
  runtime::InspectLockstepClock(config_.stack, &now, nullptr, nullptr);
  return now;
}

bool Supervisor::FaultActive(std::string* text) const {
  if (estop_ && estop_->engaged()) {
    if (text) *text = EStopText();
    return true;
  }
  const auto& children = processes_.children();
  for (std::size_t i = 0; i < children.size(); ++i) {
    const auto& c = children[i];
    if (!c.config.critical) continue;
    if (c.state != ipc::SupervisedState::kRunning) {
      if (text) *text = c.config.name + " is " + ipc::ToString(c.state) + " (" + c.reason + ")";
      return true;
    }
    if (!watches_[i].fault.empty()) {
      if (text) *text = watches_[i].fault;
      return true;
    }
  }
  return false;
}

void Supervisor::CheckHealth(int64_t now, int64_t now_clock) {
  const SupervisorConfig& sc = config_.supervisor;
  const bool lockstep = config_.clock == ClockKind::kLockstep;
  int32_t waiting_on = -1;
  int32_t master_pid = 0;
  std::vector<runtime::ParticipantInfo> participants;
  if (lockstep) {
    int64_t t = 0;
    participants = runtime::InspectLockstepClock(config_.stack, &t, &master_pid, &waiting_on);
    // A dead master's "waiting on" is stale: it waits for no one (its own death is reported by the reaper).
    if (!ipc::ProcessRunning(master_pid)) waiting_on = -1;
    if (t != last_clock_now_) {
      last_clock_now_ = t;
      clock_change_wall_ns_ = now;
    }
  }
  int32_t waited_pid = 0;
  for (const auto& p : participants)
    if (p.slot == waiting_on) waited_pid = p.pid;
  const bool clock_stalled = lockstep && now - clock_change_wall_ns_ > Seconds(sc.hang_timeout_s);

  auto& children = processes_.children();
  for (std::size_t i = 0; i < children.size(); ++i) {
    ChildStatus& c = children[i];
    Watch& w = watches_[i];
    if (c.pid <= 0) continue;
    auto fault = [&](const std::string& why) {
      if (c.config.critical) {
        safety_.OnFault(now, why, ResponseOf(c.config));
      } else {
        LOCOMANIP_LOG_WARN("non-critical: %s", why.c_str());
      }
    };
    ipc::ProcessHealth h{};
    const bool have = w.health->Read(&h) && h.pid == c.pid;
    if (!have) {
      if (c.state == ipc::SupervisedState::kStarting && now - c.started_ns > Seconds(sc.startup_timeout_s)) {
        const std::string why = c.config.name + " did not report health within " +
                                std::to_string(static_cast<int>(sc.startup_timeout_s)) + " s of starting";
        fault(why);
        processes_.KillHung(static_cast<int>(i), now, why);
      }
      continue;
    }
    if (w.health_pid != c.pid) {  // first record of this incarnation
      w.health_pid = c.pid;
      w.off_rate = false;
      w.last_heartbeat = h.heartbeat;
      w.heartbeat_change_wall_ns = now;
      w.heartbeat_change_clock_ns = now_clock;
      w.up_since_wall_ns = -1;
    }
    if (h.heartbeat != w.last_heartbeat) {
      w.last_heartbeat = h.heartbeat;
      w.heartbeat_change_wall_ns = now;
      w.heartbeat_change_clock_ns = now_clock;
    }
    // Up: the process declared set-up done (on the lockstep clock no cycle runs before time starts) or beats.
    if (c.state == ipc::SupervisedState::kStarting &&
        (h.state == ipc::ProcessState::kRunning || h.heartbeat > 0 || c.config.rate_hz <= 0)) {
      c.state = ipc::SupervisedState::kRunning;
      c.reason = "running";
      c.last_change_ns = now;
      w.up_since_wall_ns = now;
    }
    if (c.state != ipc::SupervisedState::kRunning) continue;
    if (h.state == ipc::ProcessState::kFaulted) {
      const std::string why = c.config.name + " reports a fault: " + std::string(h.status_text);
      if (w.fault != why) fault(why);
      w.fault = why;
    } else if (w.fault.rfind(c.config.name + " reports a fault", 0) == 0) {
      w.fault.clear();
    }
    if (c.config.rate_hz > 0) {
      const int64_t stalled = now - w.heartbeat_change_wall_ns;
      bool hung = false;
      std::string why;
      if (!lockstep) {
        hung = stalled > Seconds(sc.hang_timeout_s);
      } else if (c.config.clock_master) {
        hung = clock_stalled && waiting_on < 0 && stalled > Seconds(sc.hang_timeout_s);
      } else {
        // On the lockstep clock everyone stops when time stops: blame the participant the master waits for, or a
        // process whose heartbeat stood still while simulated time moved on by well more than its health
        // publication period (100 ms) and 20 of its cycles.
        const int64_t period = static_cast<int64_t>(1e9 / c.config.rate_hz);
        const int64_t sim_stall = now_clock - w.heartbeat_change_clock_ns;
        hung = stalled > Seconds(sc.hang_timeout_s) &&
               ((clock_stalled && waited_pid == c.pid) ||
                (sim_stall > std::max<int64_t>(500'000'000, 20 * period) && ipc::ProcessRunning(master_pid)));
      }
      if (hung) {
        why = c.config.name + " is hung: heartbeat stopped for " + FormatMs(stalled) +
              (lockstep && waited_pid == c.pid ? " (the lockstep clock is waiting for it)" : "");
        fault(why);
        processes_.KillHung(static_cast<int>(i), now, why);
        continue;
      }
      // Alive but off its rate: a fault of a critical process (the safety modes take it to DAMPING), a warning
      // of a non-critical one, reported when it starts; never a kill. Restarting a process that beats does not
      // give it back its rate, and for the NMPC it turns a slow plan stream into none: on the wall clock the
      // kino-centroidal baseline (41–44 Hz) was killed 1–3 times per episode and ended in a crash loop.
      const bool off_rate = w.up_since_wall_ns >= 0 && now - w.up_since_wall_ns > Seconds(sc.rate_grace_s) &&
                            h.achieved_rate_hz > 0 &&
                            std::fabs(h.achieved_rate_hz - c.config.rate_hz) > sc.rate_tolerance * c.config.rate_hz;
      if (off_rate && !w.off_rate) {
        std::ostringstream os;
        os << c.config.name << " runs at " << h.achieved_rate_hz << " Hz, outside " << c.config.rate_hz
           << " Hz ± " << static_cast<int>(sc.rate_tolerance * 100) << " %";
        fault(os.str());
        if (w.fault.empty()) w.fault = os.str();
      }
      if (!off_rate && w.fault.rfind(c.config.name + " runs at ", 0) == 0) w.fault.clear();
      w.off_rate = off_rate;
    }
    // Key channels, on the stack's clock, once the process has had its grace period.
    std::string channel_fault;
    for (std::size_t k = 0; k < c.config.channels.size(); ++k) {
      const KeyChannel& kc = c.config.channels[k];
      if (!w.channels[k]) w.channels[k] = ipc::ChannelPeek::Open(config_.stack, kc.name);
      if (w.up_since_wall_ns < 0 || now - w.up_since_wall_ns < Seconds(sc.rate_grace_s)) continue;
      if (lockstep && now_clock <= 0) continue;  // simulated time has not started: nothing can be fresh yet
      ipc::MsgHeader mh{};
      if (!w.channels[k] || !w.channels[k]->ReadHeader(&mh)) {
        channel_fault = "channel " + kc.name + " (written by " + c.config.name + ") has no data";
        break;
      }
      const int64_t age = now_clock - mh.stamp_ns;
      if (age > kc.max_age_ns) {
        channel_fault = "channel " + kc.name + " (written by " + c.config.name + ") is stale: age " + FormatMs(age) +
                        " > " + FormatMs(kc.max_age_ns);
        break;
      }
    }
    if (!channel_fault.empty() && w.fault != channel_fault) fault(channel_fault);
    if (channel_fault.empty() && w.fault.rfind("channel ", 0) == 0) w.fault.clear();
    if (!channel_fault.empty()) w.fault = channel_fault;
  }
}

std::string Supervisor::EStopText() const {
  return std::string("e-stop latched by ") + ipc::ToString(estop_->source()) + " (pid " +
         std::to_string(estop_->engaged_by_pid()) + "): locomanip clear releases it";
}

void Supervisor::RunPreflight(bool log_all) {
  preflight::Findings found = preflight::RunLocalChecks(config_);
  for (std::size_t i = 0; i < found.size(); ++i) {
    const preflight::Finding& f = found[i];
    const bool changed =
        i >= preflight_.size() || preflight_[i].status != f.status || preflight_[i].detail != f.detail;
    if (!log_all && !changed) continue;
    ipc::LogLevel level = ipc::LogLevel::kInfo;
    if (f.critical) {
      level = ipc::LogLevel::kError;
    } else if (f.status == preflight::Status::kProblem || f.status == preflight::Status::kWarning ||
               f.status == preflight::Status::kCannotCheck) {
      level = ipc::LogLevel::kWarn;
    }
    runtime::Log(level, "preflight %s: %s%s: %s%s%s", f.check.c_str(), preflight::ToString(f.status),
                 f.critical ? " (critical: arming refused)" : "", f.detail.c_str(),
                 f.fix.empty() ? "" : "; fix: ", f.fix.c_str());
  }
  preflight_ = std::move(found);
  safety_.SetArmBlocker(preflight::ArmBlocker(preflight_));
}

void Supervisor::ServeRequests(int64_t now) {
  requests_->Serve([&](const ipc::OperatorRequest& req) {
    // A critical preflight finding refuses arming until it is gone: look again (the checks are cheap).
    if (req.command == ipc::OperatorCommand::kArm && safety_.mode() == ipc::SafetyMode::kStandby)
      RunPreflight(false);
    std::string text;
    const bool active = FaultActive(&text);
    const RequestResult r = safety_.OnRequest(now, req.command, active, text);
    ipc::OperatorReply rep{};
    rep.accepted = r.accepted ? 1 : 0;
    rep.mode = safety_.mode();
    ipc::CopyText(rep.message, r.message.c_str());
    LOCOMANIP_LOG_INFO("operator request %u from '%s': %s → %s (%s)", static_cast<unsigned>(req.command), req.who,
                       r.accepted ? "accepted" : "refused", ipc::ToString(safety_.mode()), r.message.c_str());
    return rep;
  });
}

void Supervisor::Publish(int64_t now) {
  ipc::SupervisorStatus s{};
  s.mode = safety_.mode();
  s.num_processes = static_cast<uint32_t>(config_.processes.size());
  s.mode_changes = safety_.changes();
  s.mode_since_ns = safety_.since_ns();
  s.supervisor_heartbeat = ++heartbeat_;
  ipc::CopyText(s.reason, safety_.reason().c_str());
  ipc::CopyText(s.stack, config_.stack.c_str());
  ipc::CopyText(s.config_path, config_.source_path.c_str());
  status_writer_->Publish(s, now);

  ipc::SupervisedProcesses t{};
  const auto& children = processes_.children();
  t.count = static_cast<uint32_t>(std::min<std::size_t>(children.size(), ipc::kMaxSupervised));
  t.clock_lockstep = config_.clock == ClockKind::kLockstep ? 1 : 0;
  for (uint32_t i = 0; i < t.count; ++i) {
    const ChildStatus& c = children[i];
    ipc::SupervisedProcess& e = t.processes[i];
    ipc::CopyText(e.name, c.config.name.c_str());
    e.pid = c.pid;
    e.state = c.state;
    e.restarts = c.restarts;
    e.critical = c.config.critical ? 1 : 0;
    e.nominal_rate_hz = static_cast<float>(c.config.rate_hz);
    e.last_exit_code = c.last_exit_code;
    e.last_signal = c.last_signal;
    e.last_change_ns = c.last_change_ns;
    ipc::CopyText(e.reason, c.reason.c_str());
  }
  table_writer_->Publish(t, now);
  systemd_.Status(std::string(ipc::ToString(safety_.mode())) + ": " + safety_.reason());
}

void Supervisor::Cycle(int64_t now) {
  // Lockstep: restart backoffs also count on the stack's clock (ProcessManager::RestartDue), while it moves.
  // One read of the stack's clock per cycle (on the lockstep clock it lists /dev/shm and maps the clock
  // segment).
  const int64_t stack_clock = StackClockNow();
  const bool lockstep = config_.clock == ClockKind::kLockstep;
  const int64_t clock_now = lockstep ? stack_clock : -1;
  const bool clock_advancing = lockstep && last_clock_now_ >= 0 &&
                               now - clock_change_wall_ns_ <= Seconds(config_.supervisor.hang_timeout_s);
  for (const ExitEvent& e : processes_.Reap(now, clock_now)) {
    const ChildStatus& c = processes_.children()[static_cast<std::size_t>(e.index)];
    watches_[static_cast<std::size_t>(e.index)].fault.clear();
    if (c.config.critical) safety_.OnFault(now, c.config.name + " " + e.description, ResponseOf(c.config));
  }
  processes_.RestartDue(now, clock_now, clock_advancing);
  CheckHealth(now, stack_clock);
  if (!startup_done_) {
    bool all = true;
    for (const auto& c : processes_.children()) all &= c.state == ipc::SupervisedState::kRunning;
    if (all) {
      startup_done_ = true;
      safety_.OnStartupComplete(now);
      LOCOMANIP_LOG_INFO("all %zu processes running: %s", processes_.children().size(), ipc::ToString(safety_.mode()));
    } else if (now - start_wall_ns_ > Seconds(config_.supervisor.startup_timeout_s)) {
      startup_done_ = true;
      std::string text;
      FaultActive(&text);
      safety_.OnFault(now, "startup timeout: " + text);
    }
  }
  ServeRequests(now);
  if (estop_->engaged()) safety_.OnEStop(now, EStopText());
  const ipc::SafetyMode before = safety_.mode();
  // OnFault (above) enters FAULT and the tick below moves on to DAMPING: FAULT before the tick is a new fault.
  const bool fault_entered = before == ipc::SafetyMode::kFault;
  safety_.OnTick(now, FaultActive(nullptr));
  if (safety_.mode() != before) {
    const bool bad = safety_.mode() == ipc::SafetyMode::kFault ||
                     safety_.mode() == ipc::SafetyMode::kDamping ||
                     safety_.mode() == ipc::SafetyMode::kSettling;
    runtime::Log(bad ? ipc::LogLevel::kWarn : ipc::LogLevel::kInfo, "mode %s → %s: %s", ipc::ToString(before),
                 ipc::ToString(safety_.mode()), safety_.reason().c_str());
  }
  Publish(now);
  systemd_.KickWatchdog(now);
  StepBlackBox(now, fault_entered);
}

void Supervisor::StepBlackBox(int64_t now, bool fault_entered) {
  if (!black_box_->enabled()) return;
  std::string why;
  if (fault_entered) {
    if (black_box_->Trigger(now, "fault", safety_.reason(), StackClockNow(), &why)) {
      LOCOMANIP_LOG_WARN("black box: fault (%s): writing the last %.1f s of every channel, %.1f s from now, to %s",
                         safety_.reason().c_str(), config_.supervisor.black_box.seconds,
                         config_.supervisor.black_box.after_s, config_.supervisor.black_box.dir.c_str());
    } else {
      LOCOMANIP_LOG_WARN("black box: fault (%s) not dumped: %s", safety_.reason().c_str(), why.c_str());
    }
  }
  if (TakeBlackBoxSignal()) {
    const std::string reason = "operator request (SIGUSR1) in mode " + std::string(ipc::ToString(safety_.mode())) +
                               ": " + safety_.reason();
    if (black_box_->Trigger(now, "request", reason, StackClockNow(), &why)) {
      LOCOMANIP_LOG_INFO("black box: SIGUSR1: writing the last %.1f s of every channel to %s",
                         config_.supervisor.black_box.seconds, config_.supervisor.black_box.dir.c_str());
    } else {
      LOCOMANIP_LOG_WARN("black box: SIGUSR1 not served: %s", why.c_str());
    }
  }
  black_box_->Poll(now);
  for (const std::string report = black_box_->TakeAttachReport(); !report.empty();) {
    LOCOMANIP_LOG_INFO("%s", report.c_str());
    break;
  }
  if (auto d = black_box_->TakeFinished()) LogBlackBoxDump(*d);
}

void Supervisor::LogBlackBoxDump(const BlackBoxDump& d) {
  if (d.ok) {
    LOCOMANIP_LOG_WARN("black box written to %s: %llu messages on %zu channels over %.2f s, %.2f MB, in %.2f s (%s: %s)",
                       d.path.c_str(), static_cast<unsigned long long>(d.messages), d.channels, d.span_s,
                       static_cast<double>(d.bytes) / 1e6, d.write_s, d.trigger.c_str(), d.reason.c_str());
  } else {
    LOCOMANIP_LOG_ERROR("black box could not be written to %s: %s", d.path.c_str(), d.error.c_str());
  }
}

int Supervisor::Run() {
  runtime::WallClock clock;
  const int64_t period = static_cast<int64_t>(1e9 / config_.supervisor.rate_hz);
  runtime::HealthPublisher health(config_.stack, "supervisor", period);
  start_wall_ns_ = clock.Now();
  Publish(start_wall_ns_);
  // Shared memory is attached and real-time set-up done (constructor): tell systemd before the children start.
  systemd_.Ready(std::string("STARTING: ") + config_.source_path);
  processes_.StartAll(start_wall_ns_);
  // A process that could not even be started (missing executable) is a fault with that reason, not a later
  // symptom such as a stale channel.
  for (const auto& c : processes_.children()) {
    if (c.state == ipc::SupervisedState::kFailed && c.config.critical)
      safety_.OnFault(start_wall_ns_, c.config.name + " could not be started: " + c.reason);
  }
  health.SetState(ipc::ProcessState::kRunning);
  InstallBlackBoxSignalHandler();
  runtime::PeriodicLoop loop(clock, 1e9 / config_.supervisor.rate_hz, &health);
  ipc::SafetyMode logged = safety_.mode();
  loop.Run([&](const runtime::CycleInfo& ci) {
    Cycle(ci.now_ns);
    if (safety_.mode() != logged) logged = safety_.mode();
    return runtime::CycleAction::kContinue;
  });
  const int64_t now = clock.Now();
  // A dump triggered but not yet written (its after_s not elapsed) is written now, before the stack goes away.
  if (auto d = black_box_->Flush(now)) LogBlackBoxDump(*d);
  safety_.OnStop(now, "supervisor stopping (signal)");
  Publish(now);
  systemd_.Stopping("stopping");
  LOCOMANIP_LOG_INFO("stopping %zu processes", processes_.children().size());
  processes_.StopAll(config_.supervisor.stop_timeout_s);
  health.SetState(ipc::ProcessState::kStopping);
  health.PublishNow(clock.Now());
  // Normal stop: every child is gone, so no segment of the stack is in use any more.
  const int removed = ipc::UnlinkStack(config_.stack);
  LOCOMANIP_LOG_INFO("stopped; removed %d shared-memory segments", removed);
  return 0;
}

}  // namespace locomanip::daemon
