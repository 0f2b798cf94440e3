// locomanip-go2-driver: the only writer of rt/lowcmd. Each 500 Hz cycle
//   1. takes the newest rt/lowstate sample (wall clock: the cycle starts when it arrives, at most one per
//      --min-spacing periods, or without one when it is --input-grace-us late,
//      daemon/runtime/arrival_loop.hpp; lockstep clock: on the grid, waiting, bounded, for the sample of this
//      instant so the run is deterministic), checks it (CRC, finiteness; bad ones counted and dropped) and
//      publishes it as go2.state;
//   2. reads go2.command and supervisor.status and decides what goes to the motors
//      (drivers/common/output_gate.hpp): the controller's command, clamped to the motor limits, or its own
//      damping (kp = 0, kd = damping_kd) when the stack is not armed, the supervisor is stale, or the command
//      is stale — whatever the supervisor does; while the supervisor is SETTLING, its own settle
//      (drivers/go2/settle_motion.hpp): the legs lowered from where they were to the rest pose under its PD;
//   3. publishes rt/lowcmd (head FE EF, level_flag 0xFF, CRC over the zero-padded image).
// It must be the only writer of rt/lowcmd: a thread of its own looks for other writers on the domain every
// --foreign-writer-poll-ms (drivers/go2/foreign_writer_watch.hpp). While there is one, the driver damps and
// reports the fault "another LowCmd publisher on domain N: sport mode still on?" in its health record, so the
// supervisor refuses to arm and, when the stack runs, goes to FAULT → DAMPING; the log names the writer's
// process and host. Real-robot bring-up (release sport mode, network interface, domain 0): README.md.
#include <CLI/CLI.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "daemon/runtime/chain_stage.hpp"
#include "daemon/runtime/chain_wait.hpp"
#include "daemon/runtime/log.hpp"
#include "daemon/runtime/periodic_loop.hpp"
#include "daemon/runtime/process_context.hpp"
#include "drivers/common/output_gate.hpp"
#include "drivers/go2/answer_latency.hpp"
#include "drivers/go2/constants.hpp"
#include "drivers/go2/dds_link.hpp"
#include "drivers/go2/foreign_writer_watch.hpp"
#include "drivers/go2/go2_state_convert.hpp"
#include "drivers/go2/lowcmd_output.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/messages/robot.hpp"

namespace {

using namespace locomanip;

enum Counter {
  kAccepted,
  kRejected,
  kTickGaps,
  kDampingCycles,
  kStaleState,
  kLateState,
  kCommandsSent,
  kForeignWriters
};

// ProcessHealth::fault_code while another rt/lowcmd writer is on the domain.
constexpr uint32_t kFaultForeignCommander = 1;

// The monitor thread's log lines: which writers appeared, or that they are gone.
void LogForeignWriters(const std::vector<go2::ForeignWriter>& writers, uint32_t domain,
                       const std::string& reason) {
  if (writers.empty()) {
    LOCOMANIP_LOG_INFO("rt/lowcmd: no other writer on domain %u any more", domain);
    return;
  }
  for (const auto& w : writers) LOCOMANIP_LOG_WARN("%s (%s)", reason.c_str(), go2::Describe(w).c_str());
}

// The command line beyond the process options.
struct DriverOptions {
  int domain = go2::kSimulatorDomainId;
  std::string interface = "lo";
  double command_timeout_ms = 20, supervisor_timeout_ms = 200, state_timeout_ms = 20, damping_kd = 2.0;
  double lockstep_wait_ms = 2000;
  double lockstep_match_wait_s = 20;
  bool check_head = false;
  double lowstate_rate_hz = 1000.0;  // the simulator publishes every physics step; unitree_mujoco up to ~1 kHz (go2.md)
  double foreign_poll_ms = 100;
  double chain_wait_us = 1000;
  go2::SettleConfig settle_config;
  // Wall clock: cycles follow LowState arrival. At most one cycle per 0.75 period decimates a faster stream
  // (the simulator's and unitree_mujoco's 1 kHz) to every other sample, and a 500 Hz robot's samples each
  // start one; 1 ms of grace (half a period) lets a late sample still start its cycle.
  runtime::ChainStageOptions stage{true, 1000, 0.75};
};

void AddDriverOptions(CLI::App& app, DriverOptions& o) {
  app.add_option("--domain", o.domain, "DDS domain: 0 on the robot, 1 for the simulator");
  app.add_option("--interface", o.interface,
                 "network interface wired to the robot (\"lo\" for the simulator)");
  app.add_option("--command-timeout-ms", o.command_timeout_ms, "go2.command older than this → damping");
  app.add_option("--supervisor-timeout-ms", o.supervisor_timeout_ms,
                 "supervisor.status older than this → damping");
  app.add_option("--state-timeout-ms", o.state_timeout_ms,
                 "no rt/lowstate for this long is reported in health");
  app.add_option("--damping-kd", o.damping_kd, "kd of the driver's own damping command, N·m/(rad/s)")
      ->check(CLI::Range(0.0, 20.0));
  app.add_option("--lockstep-wait-ms", o.lockstep_wait_ms,
                 "lockstep clock: wait at most this long (wall) for the sample of the current instant");
  app.add_option("--lowstate-rate-hz", o.lowstate_rate_hz,
                 "rate at which the robot publishes rt/lowstate: sets the tick step that is not a gap")
      ->check(CLI::Range(1.0, 10000.0));
  app.add_option("--foreign-writer-poll-ms", o.foreign_poll_ms,
                 "look for other rt/lowcmd writers on the domain this often (a non-real-time thread)")
      ->check(CLI::Range(10.0, 10000.0));
  app.add_option("--settle-s", o.settle_config.duration_s,
                 "SETTLING: seconds to lower the legs from where they are to the rest pose (then held)")
      ->check(CLI::Range(0.1, 10.0));
  app.add_option("--settle-kp", o.settle_config.kp, "SETTLING: joint stiffness, N·m/rad")
      ->check(CLI::Range(0.f, 300.f));
  app.add_option("--settle-kd", o.settle_config.kd, "SETTLING: joint damping, N·m/(rad/s)")
      ->check(CLI::Range(0.f, 20.f));
  app.add_option(
         "--chain-wait-us", o.chain_wait_us,
         "wall clock: after publishing go2.state, wait until at most this long after the due time for the "
         "command "
         "that answers it, "
         "then write rt/lowcmd with the newest (daemon/runtime/chain_wait.hpp; 0: no wait; the lockstep "
         "clock never waits)")
      ->check(CLI::Range(0.0, 1e4));
  runtime::AddChainStageOptions(app, o.stage, "an rt/lowstate sample");
  app.add_option("--min-spacing", o.stage.min_spacing_periods,
                 "with --follow-input: start cycles at least this many periods apart (decimates a LowState "
                 "stream faster than --rate)")
      ->check(CLI::Range(0.0, 1.0))
      ->default_val(o.stage.min_spacing_periods);
  app.add_flag("--check-head", o.check_head,
               "also reject rt/lowstate with a wrong head/level_flag (our simulator)");
}

go2::Go2DdsConfig DdsConfig(const DriverOptions& o) {
  go2::Go2DdsConfig dds;
  dds.domain_id = static_cast<uint32_t>(o.domain);
  dds.network_interface = o.interface;
  return dds;
}

go2::ReaderOptions LowStateReaderOptions(const DriverOptions& o) {
  go2::ReaderOptions ropts = go2::DefaultReaderOptions<go2::LowStateImage>();
  ropts.checks.head_and_level = o.check_head;
  ropts.tick_step = go2::TickStepForRate(o.lowstate_rate_hz);
  return ropts;
}

// The driver's cycle (the steps of the header comment) and what it keeps between cycles. The constructor
// joins the domain, opens the channels and declares the health record; Cycle allocates nothing and throws
// nothing.
class Go2Driver {
 public:
  Go2Driver(runtime::ProcessContext& ctx, const DriverOptions& o)
      : ctx_(ctx),
        o_(o),
        dds_(DdsConfig(o)),
        participant_(dds_),
        state_in_(participant_, LowStateReaderOptions(o)),
        cmd_out_(participant_),
        foreign_reason_(go2::ForeignCommanderReason(dds_.domain_id)),
        foreign_(
            participant_, std::chrono::milliseconds(static_cast<int64_t>(o.foreign_poll_ms)),
            [this](const std::vector<go2::ForeignWriter>& writers) {
              LogForeignWriters(writers, dds_.domain_id, foreign_reason_);
            },
            [](const std::string& what) {
              LOCOMANIP_LOG_ERROR("rt/lowcmd foreign-writer watch: %s", what.c_str());
            }),
        state_out_(ctx.stack(), "go2.state"),
        command_in_(ctx.stack(), "go2.command"),
        gate_(ctx.stack(), static_cast<int64_t>(o.supervisor_timeout_ms * 1e6)),
        health_(ctx.health()),
        command_timeout_(static_cast<int64_t>(o.command_timeout_ms * 1e6)),
        state_timeout_(static_cast<int64_t>(o.state_timeout_ms * 1e6)),
        lockstep_(ctx.lockstep()),
        chain_wait_ns_(lockstep_ ? 0 : static_cast<int64_t>(o.chain_wait_us * 1e3)),
        output_(go2::LowCmdOutputConfig{static_cast<float>(o.damping_kd), o.settle_config}),
        answer_(ctx.timing()) {
    health_.DeclareInput(0, "rt/lowstate");
    health_.DeclareInput(1, "go2.command");
    health_.DeclareInput(2, "supervisor.status");
    const char* counters[] = {"accepted",    "rejected",   "tick_gaps",     "damping_cycles",
                              "stale_state", "late_state", "commands_sent", "foreign_lowcmd_writers"};
    for (int i = 0; i < 8; ++i) health_.DeclareCounter(i, counters[i]);
  }

  // Lockstep clock: matched both ways from our side before declaring ourselves ready (time starts only once
  // every process is ready and the stack armed). Discovery is asymmetric: the simulator waits until it sees
  // our reader and writer, but a sample it sends before our reader has seen its writer is dropped here, and
  // the first cycle then waits --lockstep-wait-ms for LowState(0) in vain, which the supervisor calls a hang
  // (seen under load at start-up). On the wall clock nothing waits: the robot may be off, and the driver must
  // damp.
  void WaitForLockstepPeers() {
    if (!lockstep_) return;
    const auto bound = std::chrono::milliseconds(static_cast<int64_t>(o_.lockstep_match_wait_s * 1e3));
    if (!state_in_.WaitForWriters(1, bound) || !cmd_out_.WaitForReaders(1, bound))
      LOCOMANIP_LOG_WARN("lockstep: rt/lowstate writer or rt/lowcmd reader not matched within %.0f s",
                         o_.lockstep_match_wait_s);
  }

  // ArrivalLoop's wait (wall clock, --follow-input): takes every rt/lowstate sample as it arrives; the first
  // at or after `earliest` starts the cycle. One that comes before `earliest` (a faster stream) is kept for
  // the cycle, and a newer one replaces it. Its time is the sample's DDS source time when that is on this
  // host's clock (the simulator) and plausible; otherwise the take's.
  runtime::Arrival WaitForLowState(int64_t earliest, int64_t deadline) noexcept {
    for (;;) {
      const int64_t now = runtime::MonotonicNowNs();
      if (state_in_.TakeLatest(&image_)) {
        pending_ = true;
        if (now >= earliest) return runtime::Arrival{true, now - SourceAgeOrZero()};
      }
      if (now >= deadline || runtime::StopRequested().load()) return runtime::Arrival{false, now};
      state_in_.WaitForData(std::chrono::nanoseconds((now < earliest ? earliest : deadline) - now));
    }
  }

  runtime::CycleAction Cycle(const runtime::CycleInfo& c) {
    TakeState(c);
    // 2. Decide the output. The supervisor's status is checked on the wall clock (it runs on it).
    int64_t sup_age = -1;
    ipc::Freshness sup_fresh;
    const drivers::GateReason supervisor = gate_.Check(runtime::MonotonicNowNs(), &sup_age, &sup_fresh);
    const ipc::Freshness cmd_fresh = command_in_.Check(c.now_ns, command_timeout_, &command_);
    const uint32_t foreign_writers = foreign_.count();
    const drivers::GateReason reason =
        output_.Decide(c.now_ns, supervisor, cmd_fresh, command_, foreign_writers, image_.motor_state, &cmd_);
    if (reason != last_reason_) {
      ctx_.rtlog().Push(ipc::LogLevel::kInfo, static_cast<uint32_t>(reason), drivers::ToString(reason),
                        static_cast<double>(c.now_ns) * 1e-9, 0, c.now_ns);
      last_reason_ = reason;
    }
    // 3. Command out: exactly one rt/lowcmd per cycle (the simulator's lockstep protocol counts on it).
    if (cmd_out_.Write(cmd_)) {
      ++sent_;
      if (reason == drivers::GateReason::kPass) answer_.OnCommandWritten(ctx_.clock().Now(), command_);
    }
    ReportHealth(c.now_ns, cmd_fresh, sup_fresh, sup_age, foreign_writers, reason);
    return runtime::CycleAction::kContinue;
  }

  // Leaving: one last damping command so the motors are not left on a controller's last command.
  void SendFinalDamping() {
    go2::FillDamping(&cmd_, static_cast<float>(o_.damping_kd));
    cmd_out_.Write(cmd_);
  }

 private:
  // 1. State in: the newest rt/lowstate sample, published as go2.state; on the wall clock, then a bounded
  // wait
  //    for the command that answers it.
  void TakeState(const runtime::CycleInfo& c) {
    bool fresh = state_in_.TakeLatest(&image_) || pending_;
    pending_ = false;
    if (lockstep_) {
      // The simulator published the sample of this instant before advancing time: wait for it (bounded), so
      // every run sees exactly the same samples.
      const uint32_t want = static_cast<uint32_t>(c.now_ns / 1'000'000);
      const int64_t give_up = runtime::MonotonicNowNs() + static_cast<int64_t>(o_.lockstep_wait_ms * 1e6);
      while ((!fresh || image_.tick < want) && runtime::MonotonicNowNs() < give_up &&
             !runtime::StopRequested().load()) {
        if (state_in_.WaitForData(std::chrono::milliseconds(5))) fresh |= state_in_.TakeLatest(&image_);
      }
      if (fresh && image_.tick < want) ++late_state_;
    }
    if (fresh) {
      go2::ToGo2State(image_, &state_);
      const auto& wc = state_in_.counters();
      state_.samples_accepted = static_cast<uint32_t>(wc.accepted);
      state_.samples_rejected =
          static_cast<uint32_t>(wc.bad_crc + wc.bad_head + wc.bad_level_flag + wc.non_finite);
      state_.tick_gaps = static_cast<uint32_t>(wc.tick_gaps);
      state_out_.Publish(state_, c.now_ns);
      last_state_ns_ = c.now_ns;
      // The age at take is wall time against the writer's clock: unknown on the lockstep clock.
      answer_.OnStateTaken(c.now_ns, lockstep_ || state_in_.newest_source_stamp_ns() == 0
                                         ? -1
                                         : go2::RealtimeNowNs() - state_in_.newest_source_stamp_ns());
      // The command computed from this sample (through the estimator; the stand controller reads it
      // directly).
      const int64_t taken = c.now_ns;
      if (chain_wait_ns_ > 0)
        runtime::WaitForNewInput(
            command_in_, &command_,
            [&](const ipc::Go2Command& k) {
              return k.estimate_sample_stamp_ns >= taken ||
                     (k.estimate_sample_stamp_ns == 0 && k.state_stamp_ns >= taken);
            },
            c.due_ns + chain_wait_ns_);
    } else if (c.now_ns - last_state_ns_ > state_timeout_) {
      ++stale_state_;
    }
  }

  // How long ago the newest sample was written, by its DDS source time: only on this host's clock (within a
  // period), else 0.
  int64_t SourceAgeOrZero() const noexcept {
    const int64_t stamp = state_in_.newest_source_stamp_ns();
    if (stamp == 0) return 0;
    const int64_t age = go2::RealtimeNowNs() - stamp;
    return age >= 0 && age < static_cast<int64_t>(ctx_.exact_period_ns()) ? age : 0;
  }

  void ReportHealth(int64_t now_ns, ipc::Freshness cmd_fresh, ipc::Freshness sup_fresh, int64_t sup_age,
                    uint32_t foreign_writers, drivers::GateReason reason) {
    health_.SetInput(
        0, now_ns - last_state_ns_ <= state_timeout_ ? ipc::Freshness::kFresh : ipc::Freshness::kStale,
        now_ns - last_state_ns_);
    health_.SetInput(1, cmd_fresh,
                     cmd_fresh == ipc::Freshness::kNoData ? -1 : now_ns - command_.header.stamp_ns);
    health_.SetInput(2, sup_fresh, sup_age);
    const auto& wc = state_in_.counters();
    health_.SetCounter(kAccepted, wc.accepted);
    health_.SetCounter(kRejected, wc.bad_crc + wc.bad_head + wc.bad_level_flag + wc.non_finite);
    health_.SetCounter(kTickGaps, wc.tick_gaps);
    health_.SetCounter(kDampingCycles, output_.damping_cycles());
    health_.SetCounter(kStaleState, stale_state_);
    health_.SetCounter(kLateState, late_state_);
    health_.SetCounter(kCommandsSent, sent_);
    health_.SetCounter(kForeignWriters, foreign_writers);
    // A second commander is a fault of the driver's, whatever the gate says: the supervisor refuses to arm
    // on it and leaves RUNNING for FAULT → DAMPING.
    if (foreign_writers > 0) {
      health_.SetFault(kFaultForeignCommander, foreign_reason_.c_str());
      // At once rather than at the next 100 ms publication: the supervisor acts on it.
      if (last_foreign_writers_ == 0) health_.PublishNow(now_ns);
    } else {
      health_.ClearFault();
      health_.SetStatusText(drivers::ToString(reason));
    }
    last_foreign_writers_ = foreign_writers;
  }

  runtime::ProcessContext& ctx_;
  const DriverOptions o_;
  const go2::Go2DdsConfig dds_;
  go2::Go2DdsParticipant participant_;
  go2::LowStateReader state_in_;
  go2::LowCmdWriter cmd_out_;
  const std::string foreign_reason_;
  go2::ForeignCommanderMonitor foreign_;  // its thread logs with dds_ and foreign_reason_, declared before it
  ipc::LatestWriter<ipc::Go2State> state_out_;
  ipc::LatestReader<ipc::Go2Command> command_in_;
  drivers::SupervisorGate gate_;
  runtime::HealthPublisher& health_;
  const int64_t command_timeout_, state_timeout_;
  const bool lockstep_;
  const int64_t chain_wait_ns_;  // how long after the due time to wait for the answering command (0: lockstep)
  go2::LowStateImage image_{};
  bool pending_ = false;  // image_ holds a sample WaitForLowState took that no cycle has published yet
  go2::LowCmdImage cmd_ = go2::CanonicalLowCmd();
  ipc::Go2State state_{};
  ipc::Go2Command command_{};
  uint64_t stale_state_ = 0, late_state_ = 0, sent_ = 0;
  int64_t last_state_ns_ = INT64_MIN / 2;
  drivers::GateReason last_reason_ = drivers::GateReason::kPass;
  uint32_t last_foreign_writers_ = 0;
  go2::LowCmdOutput output_;
  go2::AnswerLatency answer_;  // for `locomanip bench rt`; a no-op without a timing report
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"locomanip Go2 driver: rt/lowstate → go2.state, go2.command → rt/lowcmd (500 Hz)"};
  runtime::ProcessOptions options;
  runtime::AddProcessOptions(app, options, "go2-driver", 500);
  DriverOptions o;
  AddDriverOptions(app, o);
  CLI11_PARSE(app, argc, argv);

  try {
    runtime::ProcessContext ctx(options);
    Go2Driver driver(ctx, o);
    driver.WaitForLockstepPeers();
    ctx.Ready();
    runtime::RunChainStage(
        ctx, o.stage, &ctx.health(),
        [&](int64_t earliest, int64_t deadline) { return driver.WaitForLowState(earliest, deadline); },
        [&](const runtime::CycleInfo& c) { return driver.Cycle(c); });
    driver.SendFinalDamping();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "locomanip-go2-driver: %s\n", e.what());
    return 1;
  }
  return 0;
}
