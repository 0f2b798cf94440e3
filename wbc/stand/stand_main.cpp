// locomanip-stand: the stand-up / hold / lie-down controller process (500 Hz). Reads go2.state (and arm.state
// for the arm's configuration in the static load), writes go2.command for the legs and arm.command = hold for
// the arm. It begins standing up when the supervisor arms the stack, and waits (legs damped by the driver)
// otherwise. On the wall clock each cycle starts when a new go2.state arrives
// (daemon/runtime/chain_stage.hpp).
#include <CLI/CLI.hpp>

#include "daemon/runtime/chain_stage.hpp"
#include "daemon/runtime/periodic_loop.hpp"
#include "daemon/runtime/process_context.hpp"
#include "drivers/common/output_gate.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/messages/robot.hpp"
#include "locomanip/model/description.hpp"
#include "locomanip/model/multibody.hpp"
#include "wbc/stand/stand_controller.hpp"

int main(int argc, char** argv) {
  using namespace locomanip;
  CLI::App app{"locomanip stand controller: stand up, hold, lie down (joint-space PD + static load)"};
  runtime::ProcessOptions options;
  runtime::AddProcessOptions(app, options, "stand", 500);
  wbc::StandConfig config;
  std::string robot = model::DefaultRobotDescriptionPath();
  double lie_after_s = -1, state_timeout_ms = 20;
  app.add_option("--robot", robot, "robot description YAML");
  app.add_option("--stand-up-s", config.stand_up_s, "duration of the stand-up motion")->check(CLI::PositiveNumber);
  app.add_option("--lie-down-s", config.lie_down_s, "duration of the lie-down motion")->check(CLI::PositiveNumber);
  app.add_option("--kp", config.kp, "joint stiffness, N·m/rad")->check(CLI::Range(0.0, 300.0));
  app.add_option("--kd", config.kd, "joint damping, N·m/(rad/s)")->check(CLI::Range(0.0, 20.0));
  app.add_option("--lie-after", lie_after_s, "lie down this many seconds after standing up began (-1: never)");
  app.add_option("--state-timeout-ms", state_timeout_ms, "go2.state older than this: command damping");
  double chain_wait_us = 800;
  app.add_option(
         "--chain-wait-us", chain_wait_us,
         "wall clock, --follow-input=false: wait until at most this long after the due time for this "
         "period's go2.state (daemon/runtime/chain_wait.hpp; 0: no wait; the lockstep clock never waits)")
      ->check(CLI::Range(0.0, 1e4));
  runtime::ChainStageOptions stage;
  runtime::AddChainStageOptions(app, stage, "a new go2.state");
  // Accepted and ignored, so that a deployment switches between this and locomanip-wbc with one variable
  // (config/sim.yaml passes the gait to whichever controller runs); the stand controller has no gait.
  std::string ignored_gait;
  double ignored_gait_start = 0;
  app.add_option("--gait", ignored_gait, "ignored (the stand controller has no gait)");
  app.add_option("--gait-start-s", ignored_gait_start, "ignored");
  std::string ignored_dump;
  app.add_option("--dump-inputs", ignored_dump, "ignored (locomanip-wbc's QP input recording)");
  app.add_option("--arm-pd-config", ignored_dump, "ignored (locomanip-wbc's arm joint PD gains)");
  app.add_option("--world", ignored_dump,
                 "ignored (the stand controller's hold does not use the arm's inertia)");
  app.add_option("--wbc-model", ignored_dump, "ignored (locomanip-wbc's QP model)");
  app.add_option("--arm-wrench", ignored_dump, "ignored (locomanip-wbc's arm wrench source)");
  bool no_feedforward = false;
  app.add_flag("--no-feedforward", no_feedforward, "PD only, without the static-load torques");
  double supervisor_timeout_ms = 200;
  app.add_option("--supervisor-timeout-ms", supervisor_timeout_ms,
                 "supervisor.status older than this (wall ms): not armed, as the drivers' gate decides");
  CLI11_PARSE(app, argc, argv);
  config.feedforward = !no_feedforward;

  try {
    runtime::ProcessContext ctx(options);
    const auto description = model::LoadRobotDescription(robot);
    wbc::StandController controller(model::BuildRobotModel(description), config);
    ipc::LatestReader<ipc::Go2State> state_in(ctx.stack(), "go2.state");
    ipc::LatestReader<ipc::ArmState> arm_in(ctx.stack(), "arm.state");
    ipc::LatestWriter<ipc::Go2Command> legs_out(ctx.stack(), "go2.command");
    ipc::LatestWriter<ipc::ArmCommand> arm_out(ctx.stack(), "arm.command");
    drivers::SupervisorGate armed(ctx.stack(), static_cast<int64_t>(supervisor_timeout_ms * 1e6));
    const int64_t state_timeout = static_cast<int64_t>(state_timeout_ms * 1e6);

    auto& health = ctx.health();
    health.DeclareInput(0, "go2.state");
    health.DeclareInput(1, "arm.state");
    health.DeclareInput(2, "supervisor.status");
    health.DeclareCounter(0, "stale_state_cycles");
    uint64_t stale_cycles = 0;
    ipc::Go2State state{};
    ipc::ArmState arm{};
    ipc::Go2Command cmd{};
    ipc::ArmCommand arm_cmd{};
    arm_cmd.mode = ipc::ArmCommandMode::kHold;
    arm_cmd.source = 1;
    for (auto& f : arm_cmd.finger_target) f = std::numeric_limits<float>::quiet_NaN();
    int64_t stand_started = -1;

    uint64_t last_state_seq = 0;
    runtime::ChainInput input(
        state_in, &state, [&](const ipc::Go2State& s) { return s.header.seq != last_state_seq; },
        runtime::GridWaitNs(ctx, stage, chain_wait_us));

    ctx.Ready();
    runtime::RunChainStage(ctx, stage, &health, input, [&](const runtime::CycleInfo& c) {
      input.WaitOnGrid(c.due_ns);
      const ipc::Freshness fs = state_in.Check(c.now_ns, state_timeout, &state);
      last_state_seq = state.header.seq;
      const ipc::Freshness fa = arm_in.Check(c.now_ns, state_timeout, &arm);
      int64_t sup_age = -1;
      ipc::Freshness fsup;
      const bool is_armed = armed.Check(runtime::MonotonicNowNs(), &sup_age, &fsup) == drivers::GateReason::kPass;
      health.SetInput(0, fs, fs == ipc::Freshness::kNoData ? -1 : c.now_ns - state.header.stamp_ns);
      health.SetInput(1, fa, fa == ipc::Freshness::kNoData ? -1 : c.now_ns - arm.header.stamp_ns);
      health.SetInput(2, fsup, sup_age);
      if (fs != ipc::Freshness::kFresh) {
        // No trustworthy state: ask for damping rather than command a stale configuration.
        ++stale_cycles;
        cmd = ipc::Go2Command{};
        cmd.mode = ipc::LegCommandMode::kDamping;
        legs_out.Publish(cmd, c.now_ns);
        arm_out.Publish(arm_cmd, c.now_ns);
        health.SetCounter(0, stale_cycles);
        return runtime::CycleAction::kContinue;
      }
      if (!is_armed) {
        controller.Reset();
        stand_started = -1;
      } else if (controller.phase() == wbc::StandPhase::kWaiting) {
        controller.StartStandUp(c.now_ns, state);
        stand_started = c.now_ns;
      }
      if (lie_after_s >= 0 && stand_started >= 0 && controller.phase() == wbc::StandPhase::kStanding &&
          c.now_ns - stand_started >= static_cast<int64_t>(lie_after_s * 1e9)) {
        controller.StartLieDown(c.now_ns);
      }
      // The carry pose stands in until every arm joint has answered (ipc::ArmStateMeasured).
      controller.Step(c.now_ns, state, fa == ipc::Freshness::kFresh && ipc::ArmStateMeasured(arm) ? arm.q : nullptr,
                      &cmd);
      legs_out.Publish(cmd, c.now_ns);
      arm_out.Publish(arm_cmd, c.now_ns);
      health.SetStatusText(wbc::ToString(controller.phase()));
      return runtime::CycleAction::kContinue;
    });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "locomanip-stand: %s\n", e.what());
    return 1;
  }
  return 0;
}
