// locomanip-go2-driver: the only writer of rt/lowcmd. Each 500 Hz cycle
//   1. takes the newest rt/lowstate sample (wall clock: whatever has arrived; lockstep clock: waits,
//      bounded, for the sample of this instant so the run is deterministic), checks it (CRC, finiteness; bad
//      ones counted and dropped) and publishes it as go2.state;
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"locomanip Go2 driver: rt/lowstate → go2.state, go2.command → rt/lowcmd (500 Hz)"};
  runtime::ProcessOptions options;
  runtime::AddProcessOptions(app, options, "go2-driver", 500);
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
  app.add_option("--domain", domain, "DDS domain: 0 on the robot, 1 for the simulator");
  app.add_option("--interface", interface, "network interface wired to the robot (\"lo\" for the simulator)");
  app.add_option("--command-timeout-ms", command_timeout_ms, "go2.command older than this → damping");
  app.add_option("--supervisor-timeout-ms", supervisor_timeout_ms, "supervisor.status older than this → damping");
  app.add_option("--state-timeout-ms", state_timeout_ms, "no rt/lowstate for this long is reported in health");
  app.add_option("--damping-kd", damping_kd, "kd of the driver's own damping command, N·m/(rad/s)")
      ->check(CLI::Range(0.0, 20.0));
  app.add_option("--lockstep-wait-ms", lockstep_wait_ms,
                 "lockstep clock: wait at most this long (wall) for the sample of the current instant");
  app.add_option("--lowstate-rate-hz", lowstate_rate_hz,
                 "rate at which the robot publishes rt/lowstate: sets the tick step that is not a gap")
      ->check(CLI::Range(1.0, 10000.0));
  app.add_option("--foreign-writer-poll-ms", foreign_poll_ms,
                 "look for other rt/lowcmd writers on the domain this often (a non-real-time thread)")
      ->check(CLI::Range(10.0, 10000.0));
  app.add_option("--settle-s", settle_config.duration_s,
                 "SETTLING: seconds to lower the legs from where they are to the rest pose (then held)")
      ->check(CLI::Range(0.1, 10.0));
  app.add_option("--settle-kp", settle_config.kp, "SETTLING: joint stiffness, N·m/rad")
      ->check(CLI::Range(0.f, 300.f));
  app.add_option("--settle-kd", settle_config.kd, "SETTLING: joint damping, N·m/(rad/s)")
      ->check(CLI::Range(0.f, 20.f));
  app.add_option(
         "--chain-wait-us", chain_wait_us,
         "wall clock: after publishing go2.state, wait until at most this long after the due time for the "
         "command "
         "that answers it, "
         "then write rt/lowcmd with the newest (daemon/runtime/chain_wait.hpp; 0: no wait; the lockstep "
         "clock never waits)")
      ->check(CLI::Range(0.0, 1e4));
  app.add_flag("--check-head", check_head, "also reject rt/lowstate with a wrong head/level_flag (our simulator)");
  CLI11_PARSE(app, argc, argv);

  try {
    runtime::ProcessContext ctx(options);
    go2::Go2DdsConfig dds;
    dds.domain_id = static_cast<uint32_t>(domain);
    dds.network_interface = interface;
    go2::Go2DdsParticipant participant(dds);
    go2::ReaderOptions ropts = go2::DefaultReaderOptions<go2::LowStateImage>();
    ropts.checks.head_and_level = check_head;
    ropts.tick_step = go2::TickStepForRate(lowstate_rate_hz);
    go2::LowStateReader state_in(participant, ropts);
    go2::LowCmdWriter cmd_out(participant);
    const std::string foreign_reason = go2::ForeignCommanderReason(dds.domain_id);
    go2::ForeignCommanderMonitor foreign(
        participant, std::chrono::milliseconds(static_cast<int64_t>(foreign_poll_ms)),
        [&](const std::vector<go2::ForeignWriter>& writers) {
          LogForeignWriters(writers, dds.domain_id, foreign_reason);
        },
        [](const std::string& what) {
          LOCOMANIP_LOG_ERROR("rt/lowcmd foreign-writer watch: %s", what.c_str());
        });

    ipc::LatestWriter<ipc::Go2State> state_out(ctx.stack(), "go2.state");
    ipc::LatestReader<ipc::Go2Command> command_in(ctx.stack(), "go2.command");
    drivers::SupervisorGate gate(ctx.stack(), static_cast<int64_t>(supervisor_timeout_ms * 1e6));

    auto& health = ctx.health();
    health.DeclareInput(0, "rt/lowstate");
    health.DeclareInput(1, "go2.command");
    health.DeclareInput(2, "supervisor.status");
    const char* counters[] = {"accepted",    "rejected",   "tick_gaps",     "damping_cycles",
                              "stale_state", "late_state", "commands_sent", "foreign_lowcmd_writers"};
    for (int i = 0; i < 8; ++i) health.DeclareCounter(i, counters[i]);

    const int64_t command_timeout = static_cast<int64_t>(command_timeout_ms * 1e6);
    const int64_t state_timeout = static_cast<int64_t>(state_timeout_ms * 1e6);
    const bool lockstep = ctx.lockstep();
    go2::LowStateImage image{};
    go2::LowCmdImage cmd = go2::CanonicalLowCmd();
    ipc::Go2State state{};
    ipc::Go2Command command{};
    uint64_t stale_state = 0, late_state = 0, sent = 0;
    int64_t last_state_ns = INT64_MIN / 2;
    drivers::GateReason last_reason = drivers::GateReason::kPass;
    uint32_t last_foreign_writers = 0;
    go2::LowCmdOutput output(go2::LowCmdOutputConfig{static_cast<float>(damping_kd), settle_config});
    go2::AnswerLatency answer(ctx.timing());  // for `locomanip bench rt`; a no-op without a timing report

    if (lockstep) {
      // Matched both ways from our side before declaring ourselves ready (time starts only once every process
      // is ready and the stack armed). Discovery is asymmetric: the simulator waits until it sees our reader
      // and writer, but a sample it sends before our reader has seen its writer is dropped here, and the
      // first cycle then waits --lockstep-wait-ms for LowState(0) in vain, which the supervisor calls a hang
      // (seen under load at start-up). On the wall clock nothing waits: the robot may be off, and the driver
      // must damp.
      const auto bound = std::chrono::milliseconds(static_cast<int64_t>(lockstep_match_wait_s * 1e3));
      if (!state_in.WaitForWriters(1, bound) || !cmd_out.WaitForReaders(1, bound))
        LOCOMANIP_LOG_WARN("lockstep: rt/lowstate writer or rt/lowcmd reader not matched within %.0f s",
                           lockstep_match_wait_s);
    }
    const int64_t chain_wait_ns = lockstep ? 0 : static_cast<int64_t>(chain_wait_us * 1e3);

    ctx.Ready();
    runtime::PeriodicLoop loop(ctx.clock(), ctx.exact_period_ns(), &health);
    loop.Run([&](const runtime::CycleInfo& c) {
      // 1. State in.
      bool fresh = state_in.TakeLatest(&image);
      if (lockstep) {
        // The simulator published the sample of this instant before advancing time: wait for it (bounded), so
        // every run sees exactly the same samples.
        const uint32_t want = static_cast<uint32_t>(c.now_ns / 1'000'000);
        const int64_t give_up = runtime::MonotonicNowNs() + static_cast<int64_t>(lockstep_wait_ms * 1e6);
        while ((!fresh || image.tick < want) && runtime::MonotonicNowNs() < give_up &&
               !runtime::StopRequested().load()) {
          if (state_in.WaitForData(std::chrono::milliseconds(5))) fresh |= state_in.TakeLatest(&image);
        }
        if (fresh && image.tick < want) ++late_state;
      }
      if (fresh) {
        go2::ToGo2State(image, &state);
        const auto& wc = state_in.counters();
        state.samples_accepted = static_cast<uint32_t>(wc.accepted);
        state.samples_rejected = static_cast<uint32_t>(wc.bad_crc + wc.bad_head + wc.bad_level_flag + wc.non_finite);
        state.tick_gaps = static_cast<uint32_t>(wc.tick_gaps);
        state_out.Publish(state, c.now_ns);
        last_state_ns = c.now_ns;
        // The age at take is wall time against the writer's clock: unknown on the lockstep clock.
        answer.OnStateTaken(c.now_ns, lockstep || state_in.newest_source_stamp_ns() == 0
                                          ? -1
                                          : go2::RealtimeNowNs() - state_in.newest_source_stamp_ns());
        // The command computed from this sample (through the estimator; the stand controller reads it
        // directly).
        const int64_t taken = c.now_ns;
        if (chain_wait_ns > 0)
          runtime::WaitForNewInput(
              command_in, &command,
              [&](const ipc::Go2Command& k) {
                return k.estimate_sample_stamp_ns >= taken ||
                       (k.estimate_sample_stamp_ns == 0 && k.state_stamp_ns >= taken);
              },
              c.due_ns + chain_wait_ns);
      } else if (c.now_ns - last_state_ns > state_timeout) {
        ++stale_state;
      }

      // 2. Decide the output. The supervisor's status is checked on the wall clock (it runs on it).
      int64_t sup_age = -1;
      ipc::Freshness sup_fresh;
      const drivers::GateReason supervisor = gate.Check(runtime::MonotonicNowNs(), &sup_age, &sup_fresh);
      const ipc::Freshness cmd_fresh = command_in.Check(c.now_ns, command_timeout, &command);
      const uint32_t foreign_writers = foreign.count();
      const drivers::GateReason reason =
          output.Decide(c.now_ns, supervisor, cmd_fresh, command, foreign_writers, image.motor_state, &cmd);
      if (reason != last_reason) {
        ctx.rtlog().Push(ipc::LogLevel::kInfo, static_cast<uint32_t>(reason), drivers::ToString(reason),
                         static_cast<double>(c.now_ns) * 1e-9, 0, c.now_ns);
        last_reason = reason;
      }
      // 3. Command out: exactly one rt/lowcmd per cycle (the simulator's lockstep protocol counts on it).
      if (cmd_out.Write(cmd)) {
        ++sent;
        if (reason == drivers::GateReason::kPass) answer.OnCommandWritten(ctx.clock().Now(), command);
      }

      health.SetInput(0, c.now_ns - last_state_ns <= state_timeout ? ipc::Freshness::kFresh : ipc::Freshness::kStale,
                      c.now_ns - last_state_ns);
      health.SetInput(1, cmd_fresh, cmd_fresh == ipc::Freshness::kNoData ? -1 : c.now_ns - command.header.stamp_ns);
      health.SetInput(2, sup_fresh, sup_age);
      const auto& wc = state_in.counters();
      health.SetCounter(kAccepted, wc.accepted);
      health.SetCounter(kRejected, wc.bad_crc + wc.bad_head + wc.bad_level_flag + wc.non_finite);
      health.SetCounter(kTickGaps, wc.tick_gaps);
      health.SetCounter(kDampingCycles, output.damping_cycles());
      health.SetCounter(kStaleState, stale_state);
      health.SetCounter(kLateState, late_state);
      health.SetCounter(kCommandsSent, sent);
      health.SetCounter(kForeignWriters, foreign_writers);
      // A second commander is a fault of the driver's, whatever the gate says: the supervisor refuses to arm
      // on it and leaves RUNNING for FAULT → DAMPING.
      if (foreign_writers > 0) {
        health.SetFault(kFaultForeignCommander, foreign_reason.c_str());
        // At once rather than at the next 100 ms publication: the supervisor acts on it.
        if (last_foreign_writers == 0) health.PublishNow(c.now_ns);
      } else {
        health.ClearFault();
        health.SetStatusText(drivers::ToString(reason));
      }
      last_foreign_writers = foreign_writers;
      return runtime::CycleAction::kContinue;
    });
    // Leaving: one last damping command so the motors are not left on a controller's last command.
    go2::FillDamping(&cmd, static_cast<float>(damping_kd));
    cmd_out.Write(cmd);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "locomanip-go2-driver: %s\n", e.what());
    return 1;
  }
  return 0;
}
