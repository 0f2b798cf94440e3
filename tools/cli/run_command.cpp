// `locomanip run`: the one-shot main job. Brings up the supervisor with a deployment (default
// config/sim.yaml), arms the stack, runs for --duration (simulated seconds on the lockstep clock, wall
// seconds otherwise) with a progress line, then stops everything cleanly and prints (and optionally writes) a
// summary. With a simulator in the deployment its evaluation (OUT/sim_summary.json, OUT/series.csv:
// tools/sim/evaluation.hpp) is merged into the summary and plotted by the sibling `locomanip-plot`
// (OUT/velocity.png, OUT/trajectory.png; without python3 + matplotlib a one-line warning, not a failure).
// Exits 1 if any fault happened during the run, 2 on set-up errors.
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "config/loader/config_node.hpp"
#include "daemon/runtime/clock.hpp"
#include "daemon/runtime/lockstep_clock.hpp"
#include "daemon/runtime/signals.hpp"
#include "daemon/supervisor/deployment_config.hpp"
#include "ipc/mailbox.hpp"
#include "ipc/messages/system.hpp"
#include "tools/cli/commands.hpp"
#include "tools/common/child_process.hpp"
#include "tools/common/json_writer.hpp"
#include "tools/common/preset.hpp"
#include "tools/common/scheduled_kill.hpp"
#include "tools/common/stack_snapshot.hpp"
#include "tools/common/world_option.hpp"

namespace locomanip::tools {
namespace {

bool SendOperator(const std::string& stack, ipc::OperatorCommand cmd, std::string* message) {
  try {
    ipc::Mailbox<ipc::OperatorRequest, ipc::OperatorReply> box(stack, "supervisor.requests");
    ipc::OperatorRequest req{};
    req.command = cmd;
    ipc::CopyText(req.who, "locomanip-run");
    auto rep = box.Call(req, std::chrono::milliseconds(2000));
    if (!rep) {
      *message = "no answer";
      return false;
    }
    *message = rep->message;
    return rep->accepted != 0;
  } catch (const std::exception& e) {
    *message = e.what();
    return false;
  }
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The value text of `key` in a flat JSON object (strings without their quotes); empty if absent or null.
std::string FlatValue(const std::string& json, const std::string& key) {
  const std::string quoted = "\"" + key + "\"";
  auto at = json.find(quoted);
  if (at == std::string::npos) return "";
  at = json.find(':', at + quoted.size());
  if (at == std::string::npos) return "";
  at = json.find_first_not_of(" \t\n", at + 1);
  if (at == std::string::npos) return "";
  if (json[at] == '"') {
    const auto end = json.find('"', at + 1);
    return end == std::string::npos ? "" : json.substr(at + 1, end - at - 1);
  }
  const auto end = json.find_first_of(",}\n", at);
  const std::string v = json.substr(at, end == std::string::npos ? std::string::npos : end - at);
  return v == "null" ? "" : v;
}

double FlatNumber(const std::string& json, const std::string& key) {
  const std::string v = FlatValue(json, key);
  if (v.empty()) return NAN;
  try {
    return std::stod(v);
  } catch (const std::exception&) {
    return NAN;
  }
}

// Runs `program args...`, its stdout and stderr captured into *output. Returns its exit status (127: no
// exec).
int RunCaptured(const std::vector<std::string>& argv_in, std::string* output) {
  int fds[2];
  if (::pipe(fds) != 0) return 127;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(fds[1], 1);
    ::dup2(fds[1], 2);
    ::close(fds[0]);
    ::close(fds[1]);
    ExecOrExit127(argv_in);
  }
  ::close(fds[1]);
  if (pid < 0) {
    ::close(fds[0]);
    return 127;
  }
  char buf[4096];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof(buf))) != 0;) {
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    output->append(buf, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// The first line of a tool's output, for a one-line warning.
std::string FirstLine(const std::string& text) {
  const auto start = text.find_first_not_of(" \n");
  if (start == std::string::npos) return "";
  return text.substr(start, text.find('\n', start) - start);
}

// The run's plots (tools/plot/plot_run.py as the sibling locomanip-plot). Returns the PNG paths, empty when
// not plotted (then one warning line on stderr says why).
std::vector<std::string> PlotRun(const std::string& out_abs) {
  const std::string series = out_abs + "/series.csv";
  if (!std::filesystem::exists(series)) {
    std::fprintf(stderr, "locomanip run: no plots: %s was not written (no simulator in this deployment?)\n",
                 series.c_str());
    return {};
  }
  const std::string program = SelfDirectory() + "/locomanip-plot";
  if (::access(program.c_str(), X_OK) != 0) {
    std::fprintf(stderr, "locomanip run: warning: no plots: %s is missing (build tools/plot)\n",
                 program.c_str());
    return {};
  }
  std::string output;
  const int rc = RunCaptured({program, out_abs}, &output);
  if (rc == 0) {
    std::vector<std::string> pngs;
    for (const char* name : {"velocity.png", "trajectory.png", "arm_tracking.png"})
      if (std::filesystem::exists(out_abs + "/" + name)) pngs.push_back(out_abs + "/" + name);
    return pngs;
  }
  if (rc == 3)
    std::fprintf(stderr,
                 "locomanip run: warning: no plots: python3 matplotlib is not available "
                 "(install python3-matplotlib, tools/install-deps.sh)\n");
  else
    std::fprintf(stderr, "locomanip run: warning: no plots: locomanip-plot exited %d: %s\n", rc,
                 FirstLine(output).c_str());
  return {};
}

// The evaluation lines of the summary from the simulator's keys (tools/sim/evaluation.hpp).
void PrintEvaluation(const std::string& sim) {
  const std::string fell = FlatValue(sim, "fell");
  std::printf("robot: distance %.3f m in %.2f s, fell %s%s\n", FlatNumber(sim, "distance_m"),
              FlatNumber(sim, "sim_time_s"), fell == "true" ? "YES" : "no",
              fell == "true" ? (" at t = " + FlatValue(sim, "fall_time_s") + " s").c_str() : "");
  const double active = FlatNumber(sim, "command_active_s");
  const std::string reference = FlatValue(sim, "reference");
  if (!(active > 0)) {
    std::printf("tracking: no velocity command (reference %s: zero command)\n",
                reference.empty() ? "absent" : reference.c_str());
  } else {
    std::printf(
        "tracking over %.2f s of nonzero command (reference fresh %.2f s): mean/rms |error| vx %.3f/%.3f "
        "m/s, "
        "vy %.3f/%.3f m/s, yaw rate %.3f/%.3f rad/s, |v| %.3f m/s\n",
        active, FlatNumber(sim, "reference_fresh_s"), FlatNumber(sim, "track_vx_err_mean_mps"),
        FlatNumber(sim, "track_vx_err_rms_mps"), FlatNumber(sim, "track_vy_err_mean_mps"),
        FlatNumber(sim, "track_vy_err_rms_mps"), FlatNumber(sim, "track_yaw_rate_err_mean_radps"),
        FlatNumber(sim, "track_yaw_rate_err_rms_radps"), FlatNumber(sim, "track_v_err_mean_mps"));
  }
  const double plans = FlatNumber(sim, "nmpc_plans");
  if (!(plans > 0)) {
    std::printf("nmpc: no plans seen\n");
  } else {
    std::printf("nmpc: %.0f plans, %.1f %% valid, solve p50 %.2f ms, p99 %.2f ms, max %.2f ms\n", plans,
                100.0 * FlatNumber(sim, "nmpc_valid_fraction"), FlatNumber(sim, "nmpc_solve_ms_p50"),
                FlatNumber(sim, "nmpc_solve_ms_p99"), FlatNumber(sim, "nmpc_solve_ms_max"));
  }
  const double est = FlatNumber(sim, "estimator_samples");
  if (est > 0) {
    std::printf(
        "estimator vs truth: horizontal drift %.3f m over %.2f m walked (%.1f %%), velocity RMS error %.3f "
        "m/s\n",
        FlatNumber(sim, "estimator_drift_xy_m"), FlatNumber(sim, "estimator_path_m"),
        100.0 * FlatNumber(sim, "estimator_drift_per_m"), FlatNumber(sim, "estimator_velocity_rms_mps"));
  }
}

// --world-set (the preset's keys first, then the explicit ones): the run's world, derived from --world or
// else the deployment's default world, written to OUT/world.yaml. Returns the derived file ("" when nothing
// is set).
std::string DeriveRunWorld(const std::vector<std::string>& world_set, const std::string& world,
                           const std::string& config_path, const std::string& out_abs,
                           config::WorldSpec* spec) {
  if (world_set.empty()) return "";
  std::string base;
  if (!world.empty()) {
    base = ResolveWorld(world, config_path, spec);
  } else {
    const auto probe = daemon::LoadDeploymentConfig(config_path);
    if (!probe.variables.count("world"))
      throw config::ConfigError("--world-set: " + config_path + " declares no variable 'world'");
    base = probe.variables.at("world");
  }
  return DeriveWorld(base, world_set, out_abs + "/world.yaml", spec);
}

}  // namespace

int RunCommand(std::vector<std::string> args) {
  CLI::App app{"locomanip run: bring up the stack, run it for a duration, summarise, stop"};
  std::string config_path, scenario, controller, clock, summary_json, out_dir = "out/run", stack_override;
  std::string record_video, record, world, preset_name;
  std::vector<std::string> world_set;
  double duration = 10;
  int64_t seed = -1;
  bool verbose = false, no_arm = false;
  std::vector<std::string> vars;
  app.add_option("--config", config_path, "deployment YAML (default: config/sim.yaml)");
  app.add_option("--scenario", scenario, "scenario YAML for the simulator (variable 'scenario')");
  app.add_option(
      "--controller", controller,
      "decomposition (NMPC + WBC, default) | kinocentroidal (the baseline NMPC + WBC + arm PD) | stand "
      "(variables 'controller', 'gait', 'nmpc', 'arm_pd_config')");
  app.add_option("--clock", clock, "wall | lockstep (overrides the config)")
      ->check(CLI::IsMember({"wall", "lockstep"}));
  app.add_option("--duration", duration, "seconds to run: simulated on the lockstep clock, wall otherwise")
      ->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "seed for everything random (variable 'seed')");
  app.add_option("--world", world,
                 "ideal | realistic | FILE: the world the stack runs in (config/worlds/; variable 'world', "
                 "default the deployment's)");
  app.add_option(
      "--world-set", world_set,
      "KEY.PATH=VALUE: change one key of the world (compute.cpu_scale=1.56; config/worlds/README.md); "
      "the run's world is then OUT/world.yaml, named after every change; repeatable");
  app.add_option(
      "--preset", preset_name,
      "NAME|FILE: a named condition (config/presets/: paper): deployment variables and world keys, "
      "as defaults under --var and --world-set");
  app.add_option("--summary-json", summary_json, "also write the summary to this JSON file");
  app.add_option("--out", out_dir, "directory for the run's log and artefacts");
  app.add_option("--stack", stack_override, "override the config's stack name");
  app.add_option("--record-video", record_video, "render the run to this video (variable 'video')");
  app.add_option("--record", record,
                 "record every channel from time 0 into this MCAP file (locomanip-record)");
  app.add_option("--var", vars, "NAME=VALUE: any other variable of the config");
  app.add_flag("--verbose", verbose, "show the stack's log on stderr instead of writing it to OUT/stack.log");
  app.add_flag("--no-arm", no_arm, "do not arm the stack (it stays in STANDBY)");
  std::vector<std::string> kill_texts;
  app.add_option(
      "--kill", kill_texts,
      "PROCESS@SECONDS: SIGKILL that process at that run time (simulated on the lockstep clock); repeatable");
  std::reverse(args.begin(), args.end());
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (config_path.empty()) config_path = FindDefaultConfig();
  std::vector<ScheduledKill> kills;
  try {
    for (const auto& k : kill_texts) kills.push_back(ParseScheduledKill(k));
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "locomanip run: %s\n", e.what());
    return 2;
  }

  daemon::VariableOverrides overrides;
  auto set_var = [&](const std::string& k, const std::string& v) {
    overrides[k] = v;
    vars.push_back(k + "=" + v);
  };
  std::vector<std::string> given = vars;
  vars.clear();
  // --controller supplies defaults for the variables it maps to; a variable given with --var wins (e.g.
  // `--controller decomposition --var gait=stand`: the decomposition stack standing in place).
  auto set_default = [&](const std::string& k, const std::string& v) {
    for (const auto& g : given)
      if (g.compare(0, k.size() + 1, k + "=") == 0) return;
    set_var(k, v);
  };
  for (const auto& v : given) {
    const auto eq = v.find('=');
    if (eq == std::string::npos || eq == 0) {
      std::fprintf(stderr, "locomanip run: --var %s: expected NAME=VALUE\n", v.c_str());
      return 2;
    }
    set_var(v.substr(0, eq), v.substr(eq + 1));
  }
  Preset preset;
  if (!preset_name.empty()) {
    try {
      preset = LoadPreset(preset_name, config_path);
    } catch (const config::ConfigError& e) {
      std::fprintf(stderr, "locomanip run: %s\n", e.what());
      return 2;
    }
    for (const auto& [k, v] : preset.variables) set_default(k, v);
    world_set.insert(world_set.begin(), preset.world_set.begin(), preset.world_set.end());
  }
  if (!scenario.empty()) set_var("scenario", scenario);
  // --controller decomposition = the paper's stack (NMPC + WBC, trotting); kinocentroidal = the paper's
  // baseline (Section IV-D: the kino-centroidal NMPC, the same WBC, the arm tracked by the joint PD of the
  // config's kinocentroidal.yaml); stand = the stand controller alone. Anything else names a
  // locomanip-<controller> program with the config's gait.
  if (controller == "decomposition") {
    set_default("controller", "wbc");
    set_default("gait", "trot");
  } else if (controller == "kinocentroidal") {
    set_default("controller", "wbc");
    set_default("gait", "trot");
    set_default("nmpc", "nmpc-kinocentroidal");
    const std::filesystem::path kino =
        std::filesystem::path(config_path).parent_path() / "kinocentroidal.yaml";
    set_default("arm_pd_config", std::filesystem::absolute(kino).string());
    // Used by --var wbc_model=locomotion only: the baseline plans no λ_int, its arm's weight is the wrench.
    set_default("arm_wrench", "gravity");
  } else if (controller == "stand") {
    set_default("controller", "stand");
    set_default("gait", "stand");
  } else if (!controller.empty()) {
    set_default("controller", controller);
  }
  if (seed >= 0) set_var("seed", std::to_string(seed));
  if (!record_video.empty()) set_var("video", record_video);
  config::WorldSpec world_spec;
  if (!world.empty()) {
    try {
      set_var("world", ResolveWorld(world, config_path, &world_spec));
    } catch (const config::ConfigError& e) {
      std::fprintf(stderr, "locomanip run: --world %s: %s\n", world.c_str(), e.what());
      return 2;
    }
  }
  std::filesystem::create_directories(out_dir);
  const std::string out_abs = std::filesystem::canonical(out_dir).string();
  // Artefacts of an earlier run in the same folder must not be mistaken for this run's.
  for (const char* stale : {"sim_summary.json", "summary.json", "series.csv", "velocity.png",
                            "trajectory.png", "arm_tracking.png", "world.yaml"})
    std::filesystem::remove(out_abs + "/" + stale);
  try {
    const std::string derived = DeriveRunWorld(world_set, world, config_path, out_abs, &world_spec);
    if (!derived.empty()) {
      set_var("world", derived);
      world = derived;
    }
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "locomanip run: --world-set: %s\n", e.what());
    return 2;
  }

  daemon::DeploymentConfig config;
  try {
    auto probe = daemon::LoadDeploymentConfig(config_path);
    if (probe.variables.count("out_dir")) set_var("out_dir", out_abs);
    config = daemon::LoadDeploymentConfig(config_path, overrides);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "locomanip run: configuration error: %s\n", e.what());
    return 2;
  }
  if (!world.empty() && !config.variables.count("world")) {
    std::fprintf(stderr, "locomanip run: --world: %s declares no variable 'world'\n", config_path.c_str());
    return 2;
  }
  if (world.empty() && config.variables.count("world")) {  // the deployment's default world
    try {
      world_spec = config::LoadWorld(config.variables.at("world"));
    } catch (const config::ConfigError& e) {
      std::fprintf(stderr, "locomanip run: configuration error: %s\n", e.what());
      return 2;
    }
  }
  const std::string stack = stack_override.empty() ? config.stack : stack_override;
  const bool lockstep = clock.empty() ? config.clock == daemon::ClockKind::kLockstep : clock == "lockstep";

  // Start the supervisor.
  std::vector<std::string> sup_args{SelfDirectory() + "/locomanip-supervisor", "--config", config_path,
                                    "--stack", stack};
  if (!clock.empty()) sup_args.insert(sup_args.end(), {"--clock", clock});
  // On the lockstep clock the run may go many times faster than real time: the clock master itself stops time
  // at the end, so the run lasts exactly --duration simulated seconds.
  if (lockstep) {
    std::ostringstream stop;
    stop << duration;
    sup_args.insert(sup_args.end(), {"--lockstep-stop-at", stop.str()});
  }
  for (const auto& v : vars) sup_args.insert(sup_args.end(), {"--var", v});
  // The recorder is a process of the supervisor (daemon/supervisor/deployment_config.hpp AddRecorderProcess):
  // it starts with the stack, records from time 0 and finishes the file when the stack stops.
  if (!record.empty())
    sup_args.insert(sup_args.end(), {"--record", std::filesystem::absolute(record).string()});
  const std::string log_path = out_abs + "/stack.log";
  runtime::InstallStopSignalHandlers();
  const pid_t sup = ::fork();
  if (sup == 0) {
    if (!verbose) RedirectOutputToFile(log_path);
    ::signal(SIGINT, SIG_IGN);  // Ctrl-C is handled by `run`, which then stops the supervisor in order
    ExecOrExit127(sup_args);
  }
  std::fprintf(stderr, "locomanip run: %s, stack '%s', %s clock, %.1f s%s\n", config_path.c_str(),
               stack.c_str(), lockstep ? "lockstep" : "wall", duration,
               verbose ? "" : (", log " + log_path).c_str());

  auto supervisor_alive = [&]() {
    int status;
    return ::waitpid(sup, &status, WNOHANG) == 0;
  };
  const int64_t t_start = runtime::MonotonicNowNs();
  bool faulted = false, armed = false, aborted = false;
  std::string fault_reason, setup_error;
  StackSnapshot last;
  int64_t run_start_clock = -1;
  double elapsed = 0;
  // A terminal gets a progress line redrawn in place; a log file or pipe one line every 5 s.
  const bool tty = ::isatty(2) != 0;
  double last_progress_wall = -1e9;
  double fault_wall = -1, last_clock_change_wall = 0;
  int64_t last_clock_seen = -1;
  for (;;) {
    if (runtime::StopRequested().load()) {
      aborted = true;
      break;
    }
    if (!supervisor_alive()) {
      setup_error = "the supervisor exited early; see " + (verbose ? std::string("the log above") : log_path);
      break;
    }
    last = TakeSnapshot(stack);
    const double wall = static_cast<double>(runtime::MonotonicNowNs() - t_start) / 1e9;
    if (!last.running) {
      if (wall > 15) {
        setup_error = "the supervisor did not publish its status within 15 s";
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    const auto mode = last.status.mode;
    if (mode == ipc::SafetyMode::kFault || mode == ipc::SafetyMode::kDamping ||
        mode == ipc::SafetyMode::kSettling) {
      if (!faulted) {
        std::fprintf(stderr, "\nlocomanip run: FAULT: %s\n", last.status.reason);
        fault_wall = wall;
        fault_reason = last.status.reason;
      }
      faulted = true;
    }
    // A fault ends the run (after 2 s of wall time, so the damping that follows is in the record).
    if (faulted && wall - fault_wall > 2.0) break;
    if (lockstep && last.clock_now_ns != last_clock_seen) {
      last_clock_seen = last.clock_now_ns;
      last_clock_change_wall = wall;
    }
    if (mode == ipc::SafetyMode::kStandby && !armed && !no_arm && !faulted) {
      std::string msg;
      armed = SendOperator(stack, ipc::OperatorCommand::kArm, &msg);
      if (!armed) std::fprintf(stderr, "locomanip run: arm refused: %s\n", msg.c_str());
    }
    if (mode == ipc::SafetyMode::kArmed || mode == ipc::SafetyMode::kRunning) armed = true;
    const bool started = mode != ipc::SafetyMode::kStarting;
    // Lockstep: simulated time starts at 0 when the stack is armed, so the run's time is the clock itself.
    if (started && run_start_clock < 0) run_start_clock = lockstep ? 0 : runtime::MonotonicNowNs();
    if (run_start_clock >= 0) {
      const int64_t now = lockstep ? last.clock_now_ns : runtime::MonotonicNowNs();
      elapsed = static_cast<double>(now - run_start_clock) / 1e9;
      if (lockstep) elapsed = std::min(elapsed, duration);
    }
    for (auto& k : kills)
      if (run_start_clock >= 0 && KillIfDue(k, elapsed, last))
        std::fprintf(stderr, "\nlocomanip run: --kill: SIGKILL to %s (pid %d) at t = %.2f s\n",
                     k.process.c_str(), k.pid, k.done_at_s);
    int up = 0;
    for (const auto& p : last.processes) up += p.supervised.state == ipc::SupervisedState::kRunning ? 1 : 0;
    const double rate = wall > 0.1 ? elapsed / wall : 0;
    const double eta = rate > 0 ? (duration - elapsed) / rate : 0;
    if (tty || wall - last_progress_wall >= 5.0) {
      std::fprintf(
          stderr, "%s  t = %6.2f / %.2f s  %-8s  %d/%zu processes running  %.1fx real time  ETA %4.0f s   %s",
          tty ? "\r" : "", elapsed, duration, ipc::ToString(mode), up, last.processes.size(), rate,
          std::max(0.0, eta), tty ? "" : "\n");
      last_progress_wall = wall;
    }
    if (elapsed >= duration) {
      // Lockstep: simulated time reached the end when the master began its last instant; wait until every
      // participant has finished that instant (asked for a later cycle), so the last instant is complete in
      // the recording (--record) and in the outputs, whatever the machine's load.
      for (int i = 0; lockstep && i < 1000 && !runtime::StopRequested().load(); ++i) {
        int64_t now = 0;
        bool done = true;
        for (const auto& p : runtime::InspectLockstepClock(stack, &now, nullptr, nullptr))
          done &= p.evicted || p.next_due_ns > now;
        if (done) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      break;
    }
    if (lockstep && run_start_clock >= 0 && wall - last_clock_change_wall > 60.0 && elapsed < duration) {
      setup_error = "simulated time has not advanced for 60 s (is the clock master waiting for something?)";
      break;
    }
    if (wall > 15 + config.supervisor.startup_timeout_s && mode == ipc::SafetyMode::kStarting) {
      setup_error = "the stack did not leave STARTING";
      break;
    }
    // A kill due within a second is sent on time: poll every millisecond until then (a lockstep run may go at
    // many times real time).
    bool kill_near = false;
    for (const auto& k : kills) kill_near |= !k.done && k.at_s - elapsed < 1.0;
    std::this_thread::sleep_for(std::chrono::milliseconds(kill_near ? 1 : 100));
  }
  std::fprintf(stderr, "\n");
  const StackSnapshot final_snapshot = last;
  ::kill(sup, SIGTERM);
  int status = 0;
  for (int i = 0; i < 300; ++i) {
    if (::waitpid(sup, &status, WNOHANG) == sup) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (i == 299) {
      ::kill(sup, SIGKILL);
      ::waitpid(sup, &status, 0);
    }
  }
  const double wall_s = static_cast<double>(runtime::MonotonicNowNs() - t_start) / 1e9;

  JsonWriter j;
  j.BeginObject();
  j.Field("config", config_path);
  j.Field("stack", stack);
  j.Field("clock", lockstep ? "lockstep" : "wall");
  WriteWorldSummary(world_spec, j);
  j.Field("preset", preset.name);
  j.Field("preset_file", preset.source);
  j.Field("duration_s", duration);
  j.Field("ran_s", elapsed);
  j.Field("wall_time_s", wall_s);
  j.Field("faulted", faulted);
  j.Field("fault_reason", fault_reason);
  j.Field("aborted", aborted);
  j.Field("setup_error", setup_error);
  j.Field("final_mode", final_snapshot.running ? ipc::ToString(final_snapshot.status.mode) : "none");
  j.Key("kills").BeginArray();
  for (const auto& k : kills) {
    j.BeginObject();
    j.Field("process", k.process);
    j.Field("at_s", k.at_s);
    j.Field("sent", k.done);
    j.Field("sent_at_s", k.done_at_s);
    j.Field("pid", k.pid);
    j.EndObject();
  }
  j.EndArray();
  j.Key("processes").BeginObject();
  for (const auto& p : final_snapshot.processes) {
    j.Key(p.supervised.name).BeginObject();
    j.Field("restarts", p.supervised.restarts);
    j.Field("state", ipc::ToString(p.supervised.state));
    if (p.has_health) {
      j.Field("achieved_rate_hz", static_cast<double>(p.health.achieved_rate_hz));
      j.Field("cycle_p50_ms", static_cast<double>(p.health.cycle_p50_us) / 1e3);
      j.Field("cycle_p99_ms", static_cast<double>(p.health.cycle_p99_us) / 1e3);
      j.Field("cycle_max_ms", static_cast<double>(p.health.cycle_max_us) / 1e3);
      j.Field("deadline_misses", p.health.overruns);
      j.Field("cycles", p.health.cycles);
    }
    j.EndObject();
  }
  j.EndObject();  // processes
  j.EndObject();  // the summary; the simulator's keys and the plots are spliced in before its closing brace
  std::string json = j.str();
  // A simulator writes its ground-truth summary (distance, falls, ...) as a flat JSON object: merge its keys.
  const std::string sim_summary = out_abs + "/sim_summary.json";
  std::string sim;
  if (std::filesystem::exists(sim_summary)) {
    sim = ReadFile(sim_summary);
    const auto open = sim.find('{'), close = sim.rfind('}');
    if (open != std::string::npos && close != std::string::npos && close > open + 1)
      json = json.substr(0, json.size() - 1) + "," + sim.substr(open + 1, close - open - 1) + "}";
  }
  // The plots of the simulator's series; their paths join the summary.
  const std::vector<std::string> plots = sim.empty() ? std::vector<std::string>{} : PlotRun(out_abs);
  {
    JsonWriter p;
    p.BeginObject();
    p.Key("plots").BeginArray();
    for (const auto& png : plots) p.Value(png);
    p.EndArray();
    p.EndObject();
    const std::string text = p.str();
    json = json.substr(0, json.size() - 1) + "," + text.substr(1);
  }

  std::printf("\nsummary (%s clock): ran %.2f s in %.1f s wall, final mode %s%s\n",
              lockstep ? "lockstep" : "wall", elapsed, wall_s,
              final_snapshot.running ? ipc::ToString(final_snapshot.status.mode) : "none",
              faulted ? (", FAULT: " + fault_reason).c_str() : "");
  std::printf("%-16s %9s %10s %10s %10s %8s %4s\n", "process", "rate_hz", "p50_ms", "p99_ms", "max_ms",
              "misses", "rst");
  for (const auto& p : final_snapshot.processes) {
    if (!p.has_health) {
      std::printf("%-16s %9s\n", p.supervised.name, ipc::ToString(p.supervised.state));
      continue;
    }
    std::printf("%-16s %9.1f %10.3f %10.3f %10.3f %8llu %4u\n", p.supervised.name,
                static_cast<double>(p.health.achieved_rate_hz), p.health.cycle_p50_us / 1e3,
                p.health.cycle_p99_us / 1e3, p.health.cycle_max_us / 1e3,
                static_cast<unsigned long long>(p.health.overruns), p.supervised.restarts);
  }
  std::printf("%s\n", DescribeWorld(world_spec).c_str());
  if (!preset.name.empty())
    std::printf("preset: %s (%s): %s\n", preset.name.c_str(), preset.source.c_str(),
                preset.description.c_str());
  if (!sim.empty()) PrintEvaluation(sim);
  for (const auto& png : plots) std::printf("plot: %s\n", png.c_str());
  if (!setup_error.empty()) std::printf("error: %s\n", setup_error.c_str());
  std::ofstream(out_abs + "/summary.json") << json << "\n";
  if (!summary_json.empty()) {
    std::ofstream out(summary_json);
    if (!out) {
      std::fprintf(stderr, "locomanip run: cannot write %s\n", summary_json.c_str());
      return 2;
    }
    out << json << "\n";
  }
  if (!setup_error.empty()) return 2;
  return faulted || aborted ? 1 : 0;
}

}  // namespace locomanip::tools
