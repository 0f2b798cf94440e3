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
#include "drivers/teleop/go2_remote_mapping.hpp"
#include "drivers/teleop/joystick_device.hpp"
#include "drivers/teleop/joystick_mapping.hpp"
#include "drivers/teleop/script.hpp"
#include "drivers/teleop/teleop_command.hpp"
#include "ipc/estop_latch.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/messages/plan.hpp"
#include "ipc/messages/robot.hpp"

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

// The command line beyond the process options.
struct TeleopOptions {
  std::string source = "script", script_path, device = "/dev/input/js0", mapping_path;
  double state_timeout_ms = 50, reopen_interval_ms = 500;
  double time_offset_s = 0;
};

void AddTeleopOptions(CLI::App& app, TeleopOptions& t) {
  app.add_option("--source", t.source, "script | joystick | remote")
      ->check(CLI::IsMember({"script", "joystick", "remote"}));
  app.add_option("--script", t.script_path,
                 "keyframe trajectory YAML (--source script; config/teleop/README.md)");
  app.add_option(
         "--time-offset", t.time_offset_s,
         "s: the script runs this much later (< 0: earlier); bench terrain --repeats shifts the command "
         "onset by a seeded +-5 ms")
      ->check(CLI::Range(-10.0, 10.0));
  app.add_option("--device", t.device, "joystick device (--source joystick)");
  app.add_option("--mapping", t.mapping_path,
                 "pad mapping YAML (default config/teleop/ds4.yaml, or go2_remote.yaml for --source remote)");
  app.add_option("--state-timeout-ms", t.state_timeout_ms,
                 "--source remote: go2.state older than this stops the base")
      ->check(CLI::PositiveNumber);
  app.add_option("--reopen-interval-ms", t.reopen_interval_ms,
                 "--source joystick: retry opening the device this often")
      ->check(CLI::PositiveNumber);
}

// The configuration of the chosen source (exactly one is set), loaded first: a bad file fails before the
// process joins the lockstep clock or claims the channel.
struct SourceConfig {
  std::optional<teleop::ScriptTrajectory> script;
  std::optional<teleop::JoystickMapping> pad;
  std::optional<teleop::Go2RemoteMapping> remote_map;
};

SourceConfig LoadSourceConfig(const TeleopOptions& t) {
  SourceConfig s;
  if (t.source == "script") s.script = teleop::ScriptTrajectory::Load(t.script_path);
  if (t.source == "joystick") s.pad = teleop::JoystickMapping::Load(t.mapping_path);
  if (t.source == "remote") s.remote_map = teleop::Go2RemoteMapping::Load(t.mapping_path);
  return s;
}

// One teleop cycle: the source's command, made safe (a non-finite command becomes the last finite one with
// the base stopped), the e-stop button, the reference published. The constructor opens the source's device or
// input and declares its health counters; Cycle allocates nothing and throws nothing.
class Teleop {
 public:
  Teleop(runtime::ProcessContext& ctx, const TeleopOptions& t, const SourceConfig& cfg)
      : ctx_(ctx),
        health_(ctx.health()),
        script_(cfg.script),
        time_offset_s_(t.time_offset_s),
        state_timeout_(static_cast<int64_t>(t.state_timeout_ms * 1e6)),
        reference_out_(ctx.stack(), "reference"),
        estop_(ctx.stack()) {
    health_.DeclareCounter(0, "published");
    health_.DeclareCounter(1, "non_finite_commands");
    if (cfg.pad) {
      joystick_ = std::make_unique<teleop::JoystickDevice>(t.device, t.reopen_interval_ms);
      pad_teleop_.emplace(*cfg.pad);
      health_.DeclareCounter(2, "joystick_events");
      health_.DeclareCounter(3, "malformed_events");
      health_.DeclareCounter(4, "short_reads");
      health_.DeclareCounter(5, "device_losses");
      health_.DeclareCounter(6, "device_connects");
    }
    if (cfg.remote_map) {
      state_in_ = std::make_unique<ipc::LatestReader<ipc::Go2State>>(ctx.stack(), "go2.state");
      remote_teleop_.emplace(*cfg.remote_map, state_timeout_);
      health_.DeclareInput(0, "go2.state");
      health_.DeclareCounter(2, "remote_samples");
      health_.DeclareCounter(3, "remote_garbage");
      health_.DeclareCounter(4, "stopped_cycles");
    }
    teleop::StopBase(&safe_);
    if (script_) health_.SetStatusText("script running");
    if (pad_teleop_) health_.SetStatusText("waiting for the joystick: zero velocity");
    if (remote_teleop_) health_.SetStatusText("no valid remote input: zero velocity");
  }

  runtime::CycleAction Cycle(const runtime::CycleInfo& c) {
    if (t0_ == INT64_MIN) t0_ = c.now_ns;
    const double dt = previous_now_ == INT64_MIN ? 0.0 : (c.now_ns - previous_now_) * 1e-9;
    previous_now_ = c.now_ns;
    teleop::TeleopCommand cmd = script_ ? FromScript(c) : joystick_ ? FromJoystick(c, dt) : FromRemote(c);
    if (teleop::IsFinite(cmd)) {
      safe_ = cmd;
      teleop::StopBase(&safe_);
    } else {
      health_.SetCounter(1,
                         ++non_finite_);  // cannot come from validated inputs; a bug must not reach the NMPC
      cmd = safe_;
    }
    CheckEStopButton(cmd, c.now_ns);
    teleop::FillReference(cmd, &msg_);
    reference_out_.Publish(msg_, c.now_ns);
    health_.SetCounter(0, ++published_);
    return runtime::CycleAction::kContinue;
  }

 private:
  // The keyframe trajectory at the time since the first cycle (minus --time-offset); holds the last keyframe
  // after its end.
  teleop::TeleopCommand FromScript(const runtime::CycleInfo& c) {
    const double t = (c.now_ns - t0_) * 1e-9 - time_offset_s_;
    teleop::TeleopCommand cmd = script_->Sample(t);
    if (!script_ended_ && t >= script_->duration()) {
      script_ended_ = true;
      health_.SetStatusText("script done: holding the last keyframe");
      ctx_.rtlog().Push(ipc::LogLevel::kInfo, kScriptEnd, "script done, holding the last keyframe", t, 0,
                        c.now_ns);
    }
    return cmd;
  }

  // The pad's command; zero velocity while the device is absent or lost (reported once per change).
  teleop::TeleopCommand FromJoystick(const runtime::CycleInfo& c, double dt) {
    const bool connected = joystick_->Poll(&js_);
    teleop::TeleopCommand cmd = pad_teleop_->Update(js_, dt);
    if (!connected) teleop::StopBase(&cmd);  // Poll released the state on a loss; this covers "never opened"
    if (connected != was_connected_) {
      was_connected_ = connected;
      if (connected) {
        ctx_.rtlog().Push(ipc::LogLevel::kInfo, kJoystickConnected, "joystick connected", 0, 0, c.now_ns);
      } else {
        ctx_.rtlog().Push(ipc::LogLevel::kWarn, kJoystickLost, "joystick lost: zero velocity, reopening",
                          static_cast<double>(joystick_->counters().losses), 0, c.now_ns);
      }
      health_.SetStatusText(connected ? "joystick connected" : "joystick lost: zero velocity, reopening");
    }
    const teleop::JoystickCounters& k = joystick_->counters();
    health_.SetCounter(2, k.events);
    health_.SetCounter(3, k.malformed);
    health_.SetCounter(4, k.short_reads);
    health_.SetCounter(5, k.losses);
    health_.SetCounter(6, k.connects);
    return cmd;
  }

  // The Go2 remote's bytes in go2.state; zero velocity while go2.state is stale or the bytes are garbage.
  teleop::TeleopCommand FromRemote(const runtime::CycleInfo& c) {
    const ipc::Freshness f = state_in_->Check(c.now_ns, state_timeout_, &state_);
    health_.SetInput(0, f, f == ipc::Freshness::kNoData ? -1 : c.now_ns - state_.header.stamp_ns);
    const teleop::TeleopCommand cmd = remote_teleop_->Update(f == ipc::Freshness::kFresh, state_, c.now_ns);
    const bool active = remote_teleop_->active();
    if (!active) ++stopped_cycles_;
    if (active != was_active_) {
      was_active_ = active;
      ctx_.rtlog().Push(
          active ? ipc::LogLevel::kInfo : ipc::LogLevel::kWarn, active ? kRemoteBack : kRemoteLost,
          active ? "remote input valid" : "go2.state stale or remote garbage: zero velocity", 0, 0, c.now_ns);
      health_.SetStatusText(active ? "remote" : "no valid remote input: zero velocity");
    }
    health_.SetCounter(2, remote_teleop_->counters().samples);
    health_.SetCounter(3, remote_teleop_->counters().garbage);
    health_.SetCounter(4, stopped_cycles_);
    return cmd;
  }

  // The operator's e-stop button: the stack's latch, the path that needs no supervisor (daemon/README.md).
  void CheckEStopButton(const teleop::TeleopCommand& cmd, int64_t now_ns) {
    if (!cmd.estop || estop_.engaged()) return;
    estop_.Engage(joystick_ ? ipc::EStopSource::kJoystick : ipc::EStopSource::kRemote);
    ctx_.rtlog().Push(ipc::LogLevel::kWarn, kEStop,
                      "e-stop button: latch engaged (locomanip clear releases it)", 0, 0, now_ns);
    health_.SetStatusText("e-stop button pressed: latch engaged");
  }

  runtime::ProcessContext& ctx_;
  runtime::HealthPublisher& health_;
  const std::optional<teleop::ScriptTrajectory>& script_;
  const double time_offset_s_;
  const int64_t state_timeout_;
  ipc::LatestWriter<ipc::Reference> reference_out_;
  std::unique_ptr<ipc::LatestReader<ipc::Go2State>> state_in_;
  std::unique_ptr<teleop::JoystickDevice> joystick_;
  std::optional<teleop::JoystickTeleop> pad_teleop_;
  std::optional<teleop::Go2RemoteTeleop> remote_teleop_;
  ipc::EStopLatch estop_;
  teleop::JoystickState js_;
  ipc::Go2State state_{};
  ipc::Reference msg_{};
  teleop::TeleopCommand
      safe_;  // the last finite command with the base stopped: what a non-finite one becomes
  uint64_t published_ = 0, non_finite_ = 0, stopped_cycles_ = 0;
  int64_t t0_ = INT64_MIN, previous_now_ = INT64_MIN;
  bool was_connected_ = false, was_active_ = false, script_ended_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"locomanip teleop: script | joystick | Go2 remote → reference (ipc::Reference)"};
  runtime::ProcessOptions options;
  runtime::AddProcessOptions(app, options, "teleop", 50);
  options.rank = 1;  // before the NMPC (rank 2): see the header comment
  TeleopOptions t;
  AddTeleopOptions(app, t);
  CLI11_PARSE(app, argc, argv);
  if (t.source == "script" && t.script_path.empty()) {
    std::fprintf(stderr, "locomanip-teleop: --source script needs --script FILE\n");
    return 2;
  }
  if (t.mapping_path.empty()) t.mapping_path = DefaultMapping(t.source);

  try {
    const SourceConfig cfg = LoadSourceConfig(t);
    runtime::ProcessContext ctx(options);
    Teleop teleop(ctx, t, cfg);
    ctx.Ready();
    runtime::PeriodicLoop loop(ctx.clock(), ctx.exact_period_ns(), &ctx.health());
    loop.Run([&](const runtime::CycleInfo& c) { return teleop.Cycle(c); });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "locomanip-teleop: %s\n", e.what());
    return 1;
  }
  return 0;
}
