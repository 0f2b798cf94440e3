// locomanip-kinova-driver: the arm's CAN master process. Each 500 Hz cycle it drains the received CAN frames, runs
// the protocol (kinova::ArmCanMaster: torque-mode entry, watchdog, faults), sends the resulting frames and
// publishes arm.state. The controller's torques (arm.command) pass only when the supervisor has the stack ARMED or
// RUNNING and the command is fresh (drivers/common/output_gate.hpp); otherwise the master holds the arm (the arm's
// safe mode: position hold, see PROTOCOL.md) — whatever the supervisor does.
//
// Transport: SocketCAN on the robot (--transport socketcan --can-interface can0); the stand-in datagram link to
// the simulator otherwise (--transport datagram --can-link NAME, default "arm-<stack>"), carrying the same
// struct can_frame bytes.
#include <CLI/CLI.hpp>

#include <cstdio>

#include <cmath>
#include <memory>
#include <vector>

#include "daemon/runtime/periodic_loop.hpp"
#include "daemon/runtime/process_context.hpp"
#include "drivers/common/output_gate.hpp"
#include "drivers/kinova/arm_master.hpp"
#include "drivers/kinova/arm_state_output.hpp"
#include "drivers/kinova/datagram_transport.hpp"
#include "drivers/kinova/socketcan_transport.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/messages/robot.hpp"

namespace {

using namespace locomanip;

struct DriverOptions {
  std::string transport = "datagram", can_interface = "can0", can_link;
  double command_timeout_ms = 20, supervisor_timeout_ms = 200, link_lost_ms = 50, grid_offset_us = 0;
};

void AddDriverOptions(CLI::App& app, DriverOptions& o) {
  app.add_option("--transport", o.transport, "socketcan (robot) | datagram (stand-in link to the simulator)")
      ->check(CLI::IsMember({"socketcan", "datagram"}));
  app.add_option("--can-interface", o.can_interface, "SocketCAN interface");
  app.add_option("--can-link", o.can_link, "stand-in link name (default arm-<stack>)");
  app.add_option("--command-timeout-ms", o.command_timeout_ms, "arm.command older than this → hold");
  app.add_option("--supervisor-timeout-ms", o.supervisor_timeout_ms,
                 "supervisor.status older than this → hold");
  app.add_option(
         "--link-lost-ms", o.link_lost_ms,
         "no frame from the arm for this long once it answered: the link is lost (a fault; arm.state is "
         "no longer published, so every reader sees it stale)")
      ->check(CLI::Range(5.0, 10000.0));
  app.add_option(
         "--grid-offset-us", o.grid_offset_us,
         "wall clock: run the cycles this long after the 2 ms grid's instants, which the simulator's "
         "1 kHz steps and the Go2 chain also start at (issue #22's wake-up test); ignored on the lockstep "
         "clock")
      ->check(CLI::Range(0.0, 1999.0));
}

// The arm's CAN bus: SocketCAN, or the stand-in datagram link to the simulator (default name arm-<stack>).
std::unique_ptr<kinova::CanTransport> OpenBus(const DriverOptions& o, const std::string& stack) {
  if (o.transport == "socketcan") {
    kinova::SocketCanConfig cfg;
    cfg.interface = o.can_interface;
    cfg.filters = kinova::MasterReceiveFilters();
    return std::make_unique<kinova::SocketCanTransport>(kinova::SocketCanTransport::Open(cfg));
  }
  const std::string link = o.can_link.empty() ? "arm-" + stack : o.can_link;
  return std::make_unique<kinova::DatagramCanTransport>(
      kinova::DatagramCanTransport::Open(kinova::DatagramCanConfig::ForLink(link, kinova::LinkEnd::kMaster)));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"locomanip Kinova driver: CAN ↔ arm.state / arm.command (500 Hz)"};
  runtime::ProcessOptions options;
  runtime::AddProcessOptions(app, options, "kinova-driver", 500);
  DriverOptions o;
  AddDriverOptions(app, o);
  CLI11_PARSE(app, argc, argv);

  try {
    runtime::ProcessContext ctx(options);
    std::unique_ptr<kinova::CanTransport> bus = OpenBus(o, ctx.stack());
    kinova::ArmCanMaster master;
    ipc::LatestWriter<ipc::ArmState> state_out(ctx.stack(), "arm.state");
    ipc::LatestReader<ipc::ArmCommand> command_in(ctx.stack(), "arm.command");
    drivers::SupervisorGate gate(ctx.stack(), static_cast<int64_t>(o.supervisor_timeout_ms * 1e6));
    const int64_t command_timeout = static_cast<int64_t>(o.command_timeout_ms * 1e6);

    auto& health = ctx.health();
    health.DeclareInput(0, "arm.command");
    health.DeclareInput(1, "supervisor.status");
    const char* names[] = {"frames_received", "frames_rejected", "feedback_missing", "hold_cycles",
                           "handshake_resends", "faults_raised", "input_clamped", "send_errors"};
    for (int i = 0; i < 8; ++i) health.DeclareCounter(i, names[i]);

    std::vector<can_frame> rx(256);
    kinova::FrameBatch tx;
    ipc::ArmCommand command{};
    ipc::ArmState state{};
    uint64_t hold_cycles = 0, send_errors = 0, entry_attempts = 0;
    bool started = false;
    int64_t first_start_ns = 0, failed_at_ns = -1;
    // On the wall clock the actuators (or the simulator) may come up after this process: a failed torque-mode
    // entry is retried every second, and only reported as a fault once it has kept failing for entry_give_up.
    const int64_t entry_retry_ns = 1'000'000'000, entry_give_up_ns = 15'000'000'000;
    // The arm's link: the time of the newest frame from the arm (-1: none yet). Found by the fault bench
    // (`bench faults` cut-can): with the link cut the driver kept publishing arm.state, freshly stamped but
    // frozen, so neither the supervisor nor the controllers saw the arm was gone.
    const int64_t link_lost_ns = static_cast<int64_t>(o.link_lost_ms * 1e6);
    int64_t last_frame_ns = -1;
    bool link_lost = false;
    char link_lost_text[96];

    ctx.Ready();
    const int64_t grid_offset_ns = ctx.lockstep() ? 0 : static_cast<int64_t>(o.grid_offset_us * 1e3);
    runtime::PeriodicLoop loop(ctx.clock(), ctx.exact_period_ns(), &health, grid_offset_ns);
    loop.Run([&](const runtime::CycleInfo& c) {
      if (!started) {
        master.Start(c.now_ns);
        started = true;
        first_start_ns = c.now_ns;
        ++entry_attempts;
      }
      if (master.phase() == kinova::MasterPhase::kFailed) {
        if (failed_at_ns < 0) failed_at_ns = c.now_ns;
        if (c.now_ns - failed_at_ns >= entry_retry_ns && c.now_ns - first_start_ns < entry_give_up_ns) {
          master.Start(c.now_ns);
          failed_at_ns = -1;
          ++entry_attempts;
        }
      }
      std::size_t n = 0;
      while (n < rx.size() && bus->Receive(&rx[n], std::chrono::nanoseconds(0)) == kinova::TransportStatus::kOk) ++n;
      if (n > 0) last_frame_ns = c.now_ns;
      const bool was_link_lost = link_lost;
      link_lost = last_frame_ns >= 0 && c.now_ns - last_frame_ns > link_lost_ns;

      int64_t sup_age = -1;
      ipc::Freshness sup_fresh;
      drivers::GateReason reason = gate.Check(runtime::MonotonicNowNs(), &sup_age, &sup_fresh);
      const ipc::Freshness cmd_fresh = command_in.Check(c.now_ns, command_timeout, &command);
      if (reason == drivers::GateReason::kPass) {
        if (cmd_fresh != ipc::Freshness::kFresh) {
          reason = drivers::GateReason::kCommandStale;
        } else if (command.mode != ipc::ArmCommandMode::kTorque) {
          reason = drivers::GateReason::kCommandSafe;
        }
      }
      kinova::ArmInput input;
      if (reason == drivers::GateReason::kPass) {
        input.stamp_ns = c.now_ns;
        for (int j = 0; j < kinova::kNumJoints; ++j) input.tau[static_cast<std::size_t>(j)] = command.tau[j];
      } else {
        // No fresh input: the master's own watchdog sends hold commands at the measured position.
        input.stamp_ns = INT64_MIN / 2;
        ++hold_cycles;
      }
      for (int f = 0; f < kinova::kNumFingers; ++f)
        input.finger_target[static_cast<std::size_t>(f)] =
            cmd_fresh == ipc::Freshness::kFresh ? static_cast<double>(command.finger_target[f]) : kinova::kNoFingerCommand;
      master.Step(c.now_ns, input, std::span<const can_frame>(rx.data(), n), &tx);
      for (const can_frame& f : tx.view())
        if (bus->Send(f) != kinova::TransportStatus::kOk) ++send_errors;

      kinova::FillArmState(master, &state);
      const auto& mc = master.counters();
      if (!link_lost) state_out.Publish(state, c.now_ns);  // lost: arm.state goes stale for every reader

      health.SetInput(0, cmd_fresh, cmd_fresh == ipc::Freshness::kNoData ? -1 : c.now_ns - command.header.stamp_ns);
      health.SetInput(1, sup_fresh, sup_age);
      const uint64_t values[] = {mc.frames_received, mc.frames_rejected, mc.feedback_missing, hold_cycles,
                                 mc.handshake_resends, mc.faults_raised, mc.input_clamped, send_errors};
      for (int i = 0; i < 8; ++i) health.SetCounter(i, values[i]);
      health.SetStatusText(kinova::ToString(master.phase()));
      if (master.phase() == kinova::MasterPhase::kFailed && c.now_ns - first_start_ns >= entry_give_up_ns) {
        health.SetFault(1, "arm torque-mode entry failed (retried for 15 s)");
      } else if (link_lost) {
        std::snprintf(link_lost_text, sizeof(link_lost_text),
                      "arm link lost: no frame from the arm for %.0f ms",
                      static_cast<double>(c.now_ns - last_frame_ns) * 1e-6);
        health.SetFault(2, link_lost_text);
        if (!was_link_lost) health.PublishNow(c.now_ns);  // at once, not at the next 100 ms publication
      } else {
        health.ClearFault();
      }
      return runtime::CycleAction::kContinue;
    });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "locomanip-kinova-driver: %s\n", e.what());
    return 1;
  }
  return 0;
}
