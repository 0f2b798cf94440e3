// locomanip-teleop: writes the NMPC's command input, ipc::Reference on "reference", at --rate (50 Hz) from
// one of three sources (--source):
//   script    a keyframe trajectory (--script FILE, script.hpp), time measured on the process clock from its
//   first
//             cycle, so on the lockstep clock a scripted run is the same every time;
//   joystick  a Linux joystick (--device, joystick_device.hpp) mapped by --mapping (config/teleop/ds4.yaml);
//             device absent or lost: zero velocity, reported in health, reopened every --reopen-interval-ms;
//   remote    the Go2 wireless remote bytes in go2.state (go2_remote.hpp) mapped by --mapping
//             (config/teleop/go2_remote.yaml); go2.state stale: zero velocity.
// Lockstep rank 1 by default: after the drivers (0) publish state, before the NMPC (2) reads the reference at
// the same instant. The loop allocates nothing, throws nothing and does no I/O but the joystick's
// non-blocking read.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "daemon/runtime/periodic_loop.hpp"
#include "daemon/runtime/process_context.hpp"
#include "ipc/estop_latch.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/messages/plan.hpp"
#include "ipc/messages/robot.hpp"
#include "tools/teleop/go2_remote_mapping.hpp"
#include "tools/teleop/joystick_device.hpp"
#include "tools/teleop/joystick_mapping.hpp"
#include "tools/teleop/script.hpp"
#include "tools/teleop/teleop_command.hpp"

namespace {

using namespace locomanip;

// Log codes of the real-time ring (LogEvent::code).
enum LogCode : uint32_t {
  kJoystickConnected = 1,
  kJoystickLost = 2,
  kRemoteLost = 3,
  kRemoteBack = 4,
  kScriptEnd = 5,
  kEStop = 6
};

std::string DefaultMapping(const std::string& source) {
  const char* file = source == "remote" ? "go2_remote.yaml" : "ds4.yaml";
  return std::string(LOCOMANIP_TELEOP_CONFIG_DIR) + "/" + file;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"locomanip teleop: script | joystick | Go2 remote → reference (ipc::Reference)"};
  runtime::ProcessOptions options;
  runtime::AddProcessOptions(app, options, "teleop", 50);
  options.rank = 1;  // before the NMPC (rank 2): see the header comment
  std::string source = "script", script_path, device = "/dev/input/js0", mapping_path;
  double state_timeout_ms = 50, reopen_interval_ms = 500;
  app.add_option("--source", source, "script | joystick | remote")
      ->check(CLI::IsMember({"script", "joystick", "remote"}));
  app.add_option("--script", script_path,
                 "keyframe trajectory YAML (--source script; config/teleop/README.md)");
  double time_offset_s = 0;
  app.add_option(
         "--time-offset", time_offset_s,
         "s: the script runs this much later (< 0: earlier); bench terrain --repeats shifts the command "
         "onset by a seeded +-5 ms")
      ->check(CLI::Range(-10.0, 10.0));
  app.add_option("--device", device, "joystick device (--source joystick)");
  app.add_option("--mapping", mapping_path,
                 "pad mapping YAML (default config/teleop/ds4.yaml, or go2_remote.yaml for --source remote)");
  app.add_option("--state-timeout-ms", state_timeout_ms,
                 "--source remote: go2.state older than this stops the base")
      ->check(CLI::PositiveNumber);
  app.add_option("--reopen-interval-ms", reopen_interval_ms,
                 "--source joystick: retry opening the device this often")
      ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  if (source == "script" && script_path.empty()) {
    std::fprintf(stderr, "locomanip-teleop: --source script needs --script FILE\n");
    return 2;
  }
  if (mapping_path.empty()) mapping_path = DefaultMapping(source);

  try {
    // Configuration first: a bad file fails before the process joins the lockstep clock or claims the
    // channel.
    std::optional<teleop::ScriptTrajectory> script;
    std::optional<teleop::JoystickMapping> pad;
    std::optional<teleop::Go2RemoteMapping> remote_map;
    if (source == "script") script = teleop::ScriptTrajectory::Load(script_path);
    if (source == "joystick") pad = teleop::JoystickMapping::Load(mapping_path);
    if (source == "remote") remote_map = teleop::Go2RemoteMapping::Load(mapping_path);

    runtime::ProcessContext ctx(options);
    ipc::LatestWriter<ipc::Reference> reference_out(ctx.stack(), "reference");
    std::unique_ptr<ipc::LatestReader<ipc::Go2State>> state_in;
    std::unique_ptr<teleop::JoystickDevice> joystick;
    std::optional<teleop::JoystickTeleop> pad_teleop;
    std::optional<teleop::Go2RemoteTeleop> remote_teleop;
    const int64_t state_timeout = static_cast<int64_t>(state_timeout_ms * 1e6);

    auto& health = ctx.health();
    health.DeclareCounter(0, "published");
    health.DeclareCounter(1, "non_finite_commands");
    if (pad) {
      joystick = std::make_unique<teleop::JoystickDevice>(device, reopen_interval_ms);
      pad_teleop.emplace(*pad);
      health.DeclareCounter(2, "joystick_events");
      health.DeclareCounter(3, "malformed_events");
      health.DeclareCounter(4, "short_reads");
      health.DeclareCounter(5, "device_losses");
      health.DeclareCounter(6, "device_connects");
    }
    if (remote_map) {
      state_in = std::make_unique<ipc::LatestReader<ipc::Go2State>>(ctx.stack(), "go2.state");
      remote_teleop.emplace(*remote_map, state_timeout);
      health.DeclareInput(0, "go2.state");
      health.DeclareCounter(2, "remote_samples");
      health.DeclareCounter(3, "remote_garbage");
      health.DeclareCounter(4, "stopped_cycles");
    }

    ipc::EStopLatch estop(ctx.stack());
    teleop::JoystickState js;
    ipc::Go2State state{};
    ipc::Reference msg{};
    // The last finite command with the base stopped: what a non-finite one becomes.
    teleop::TeleopCommand safe;
    teleop::StopBase(&safe);
    uint64_t published = 0, non_finite = 0, stopped_cycles = 0;
    int64_t t0 = INT64_MIN, previous_now = INT64_MIN;
    bool was_connected = false, was_active = false, script_ended = false;
    if (script) health.SetStatusText("script running");
    if (pad) health.SetStatusText("waiting for the joystick: zero velocity");
    if (remote_map) health.SetStatusText("no valid remote input: zero velocity");

    ctx.Ready();
    runtime::PeriodicLoop loop(ctx.clock(), ctx.exact_period_ns(), &health);
    loop.Run([&](const runtime::CycleInfo& c) {
      if (t0 == INT64_MIN) t0 = c.now_ns;
      const double dt = previous_now == INT64_MIN ? 0.0 : (c.now_ns - previous_now) * 1e-9;
      previous_now = c.now_ns;
      teleop::TeleopCommand cmd;

      if (script) {
        const double t = (c.now_ns - t0) * 1e-9 - time_offset_s;
        cmd = script->Sample(t);
        if (!script_ended && t >= script->duration()) {
          script_ended = true;
          health.SetStatusText("script done: holding the last keyframe");
          ctx.rtlog().Push(ipc::LogLevel::kInfo, kScriptEnd, "script done, holding the last keyframe", t, 0,
                           c.now_ns);
        }
      } else if (joystick) {
        const bool connected = joystick->Poll(&js);
        cmd = pad_teleop->Update(js, dt);
        if (!connected)
          teleop::StopBase(&cmd);  // Poll released the state on a loss; this covers "never opened"
        if (connected != was_connected) {
          was_connected = connected;
          if (connected) {
            ctx.rtlog().Push(ipc::LogLevel::kInfo, kJoystickConnected, "joystick connected", 0, 0, c.now_ns);
          } else {
            ctx.rtlog().Push(ipc::LogLevel::kWarn, kJoystickLost, "joystick lost: zero velocity, reopening",
                             static_cast<double>(joystick->counters().losses), 0, c.now_ns);
          }
          health.SetStatusText(connected ? "joystick connected" : "joystick lost: zero velocity, reopening");
        }
        const teleop::JoystickCounters& k = joystick->counters();
        health.SetCounter(2, k.events);
        health.SetCounter(3, k.malformed);
        health.SetCounter(4, k.short_reads);
        health.SetCounter(5, k.losses);
        health.SetCounter(6, k.connects);
      } else {
        const ipc::Freshness f = state_in->Check(c.now_ns, state_timeout, &state);
        health.SetInput(0, f, f == ipc::Freshness::kNoData ? -1 : c.now_ns - state.header.stamp_ns);
        cmd = remote_teleop->Update(f == ipc::Freshness::kFresh, state, c.now_ns);
        const bool active = remote_teleop->active();
        if (!active) ++stopped_cycles;
        if (active != was_active) {
          was_active = active;
          ctx.rtlog().Push(active ? ipc::LogLevel::kInfo : ipc::LogLevel::kWarn,
                           active ? kRemoteBack : kRemoteLost,
                           active ? "remote input valid" : "go2.state stale or remote garbage: zero velocity",
                           0, 0, c.now_ns);
          health.SetStatusText(active ? "remote" : "no valid remote input: zero velocity");
        }
        health.SetCounter(2, remote_teleop->counters().samples);
        health.SetCounter(3, remote_teleop->counters().garbage);
        health.SetCounter(4, stopped_cycles);
      }

      if (teleop::IsFinite(cmd)) {
        safe = cmd;
        teleop::StopBase(&safe);
      } else {
        health.SetCounter(1,
                          ++non_finite);  // cannot come from validated inputs; a bug must not reach the NMPC
        cmd = safe;
      }
      // The operator's e-stop button: the stack's latch, the path that needs no supervisor
      // (daemon/README.md).
      if (cmd.estop && !estop.engaged()) {
        estop.Engage(joystick ? ipc::EStopSource::kJoystick : ipc::EStopSource::kRemote);
        ctx.rtlog().Push(ipc::LogLevel::kWarn, kEStop,
                         "e-stop button: latch engaged (locomanip clear releases it)", 0, 0, c.now_ns);
        health.SetStatusText("e-stop button pressed: latch engaged");
      }
      teleop::FillReference(cmd, &msg);
      reference_out.Publish(msg, c.now_ns);
      health.SetCounter(0, ++published);
      return runtime::CycleAction::kContinue;
    });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "locomanip-teleop: %s\n", e.what());
    return 1;
  }
  return 0;
}
