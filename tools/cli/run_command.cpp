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
#include "record/json.hpp"
#include "tools/cli/commands.hpp"
#include "tools/common/child_process.hpp"
#include "tools/common/json_writer.hpp"
#include "tools/common/preset.hpp"
#include "tools/common/run_condition.hpp"
#include "tools/common/scheduled_kill.hpp"
#include "tools/common/scheduled_stop.hpp"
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

// The member `key` of the simulator's summary: a number (NaN if absent, null or not a number), or its text
// (a string unquoted, a number or boolean as JSON; "" if absent or null).
double SimNumber(const record::Json& sim, const std::string& key) {
  const auto it = sim.find(key);
  return it != sim.end() && it->is_number() ? it->get<double>() : NAN;
}
std::string SimText(const record::Json& sim, const std::string& key) {
  const auto it = sim.find(key);
  if (it == sim.end() || it->is_null()) return "";
  return it->is_string() ? it->get<std::string>() : record::DumpJson(*it);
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
void PrintEvaluation(const record::Json& sim) {
  const std::string fell = SimText(sim, "fell");
  std::printf("robot: distance %.3f m in %.2f s, fell %s%s\n", SimNumber(sim, "distance_m"),
              SimNumber(sim, "sim_time_s"), fell == "true" ? "YES" : "no",
              fell == "true" ? (" at t = " + SimText(sim, "fall_time_s") + " s").c_str() : "");
  const double active = SimNumber(sim, "command_active_s");
  const std::string reference = SimText(sim, "reference");
  if (!(active > 0)) {
    std::printf("tracking: no velocity command (reference %s: zero command)\n",
                reference.empty() ? "absent" : reference.c_str());
  } else {
    std::printf(
        "tracking over %.2f s of nonzero command (reference fresh %.2f s): mean/rms |error| vx %.3f/%.3f "
        "m/s, "
        "vy %.3f/%.3f m/s, yaw rate %.3f/%.3f rad/s, |v| %.3f m/s\n",
        active, SimNumber(sim, "reference_fresh_s"), SimNumber(sim, "track_vx_err_mean_mps"),
        SimNumber(sim, "track_vx_err_rms_mps"), SimNumber(sim, "track_vy_err_mean_mps"),
        SimNumber(sim, "track_vy_err_rms_mps"), SimNumber(sim, "track_yaw_rate_err_mean_radps"),
        SimNumber(sim, "track_yaw_rate_err_rms_radps"), SimNumber(sim, "track_v_err_mean_mps"));
  }
  const double plans = SimNumber(sim, "nmpc_plans");
  if (!(plans > 0)) {
    std::printf("nmpc: no plans seen\n");
  } else {
    std::printf("nmpc: %.0f plans, %.1f %% valid, solve p50 %.2f ms, p99 %.2f ms, max %.2f ms\n", plans,
                100.0 * SimNumber(sim, "nmpc_valid_fraction"), SimNumber(sim, "nmpc_solve_ms_p50"),
                SimNumber(sim, "nmpc_solve_ms_p99"), SimNumber(sim, "nmpc_solve_ms_max"));
  }
  const double est = SimNumber(sim, "estimator_samples");
  if (est > 0) {
    std::printf(
        "estimator vs truth: horizontal drift %.3f m over %.2f m walked (%.1f %%), velocity RMS error %.3f "
        "m/s\n",
        SimNumber(sim, "estimator_drift_xy_m"), SimNumber(sim, "estimator_path_m"),
        100.0 * SimNumber(sim, "estimator_drift_per_m"), SimNumber(sim, "estimator_velocity_rms_mps"));
  }
}

// The command line of `locomanip run`, as given.
struct RunOptions {
  std::string config_path, scenario, controller, clock, summary_json, out_dir = "out/run", stack_override;
  std::string record_video, record, world, preset_name;
  std::vector<std::string> world_set, vars, kill_texts, stop_texts;
  double duration = 10;
  int64_t seed = -1;
  bool verbose = false, no_arm = false;
};

void AddRunOptions(CLI::App& app, RunOptions& o) {
  app.add_option("--config", o.config_path, "deployment YAML (default: config/sim.yaml)");
  app.add_option("--scenario", o.scenario, "scenario YAML for the simulator (variable 'scenario')");
  app.add_option(
      "--controller", o.controller,
      "decomposition (NMPC + WBC, default) | kinocentroidal (the baseline NMPC + WBC + arm PD) | stand "
      "(variables 'controller', 'gait', 'nmpc', 'arm_pd_config')");
  app.add_option("--clock", o.clock, "wall | lockstep (overrides the config)")
      ->check(CLI::IsMember({"wall", "lockstep"}));
  app.add_option("--duration", o.duration, "seconds to run: simulated on the lockstep clock, wall otherwise")
      ->check(CLI::PositiveNumber);
  app.add_option("--seed", o.seed, "seed for everything random (variable 'seed')");
  app.add_option("--world", o.world,
                 "ideal | realistic | FILE: the world the stack runs in (config/worlds/; variable 'world', "
                 "default the deployment's)");
  app.add_option(
      "--world-set", o.world_set,
      "KEY.PATH=VALUE: change one key of the world (compute.cpu_scale=1.56; config/worlds/README.md); "
      "the run's world is then OUT/world.yaml, named after every change; repeatable");
  app.add_option(
      "--preset", o.preset_name,
      "NAME|FILE: a named condition (config/presets/: paper): deployment variables and world keys, "
      "as defaults under --var and --world-set");
  app.add_option("--summary-json", o.summary_json, "also write the summary to this JSON file");
  app.add_option("--out", o.out_dir, "directory for the run's log and artefacts");
  app.add_option("--stack", o.stack_override, "override the config's stack name");
  app.add_option("--record-video", o.record_video, "render the run to this video (variable 'video')");
  app.add_option("--record", o.record,
                 "record every channel from time 0 into this MCAP file (locomanip-record)");
  app.add_option("--var", o.vars, "NAME=VALUE: any other variable of the config");
  app.add_flag("--verbose", o.verbose,
               "show the stack's log on stderr instead of writing it to OUT/stack.log");
  app.add_flag("--no-arm", o.no_arm, "do not arm the stack (it stays in STANDBY)");
  app.add_option("--kill", o.kill_texts,
                 "PROCESS@SECONDS: SIGKILL that process at that run time (simulated on the lockstep clock); "
                 "repeatable");
  app.add_option("--stop", o.stop_texts,
                 "PROCESS@SECONDS/DURATION: SIGSTOP that process at that run time and SIGCONT it DURATION "
                 "seconds later (nmpc@9.5/2); repeatable");
}

// What the run is set up with before anything starts.
struct RunSetup {
  RunCondition condition;
  daemon::VariableOverrides overrides;  // every variable the run sets
  std::vector<std::string> vars;        // the same as --var arguments of the supervisor, in order
  std::vector<ScheduledKill> kills;
  std::vector<ScheduledStop> stops;
  std::string out_abs;
  daemon::DeploymentConfig config;
  config::WorldSpec world_spec;  // the world the run is in (the deployment's default one included)
  std::string stack;
  bool lockstep = false;
};

// Fails with its message on stderr: the exit status 2 of a set-up error.
bool Refuse(const std::string& message) {
  std::fprintf(stderr, "locomanip run: %s\n", message.c_str());
  return false;
}

// The deployment variables of the run: --var, then the preset's (tools/common/run_condition.hpp), then the
// defaults --controller maps to (a variable given with --var wins: `--controller decomposition --var
// gait=stand` is the decomposition stack standing in place), then the run's own (scenario, seed, video,
// world).
bool ComposeVariables(const RunOptions& o, RunSetup* s) {
  auto set_var = [&](const std::string& k, const std::string& v) {
    s->overrides[k] = v;
    s->vars.push_back(k + "=" + v);
  };
  auto set_default = [&](const std::string& k, const std::string& v) {
    for (const auto& g : o.vars)
      if (g.compare(0, k.size() + 1, k + "=") == 0) return;
    set_var(k, v);
  };
  for (const auto& v : o.vars) {
    const auto eq = v.find('=');
    if (eq == std::string::npos || eq == 0) return Refuse("--var " + v + ": expected NAME=VALUE");
    set_var(v.substr(0, eq), v.substr(eq + 1));
  }
  // The preset's variables under the explicit ones; the world resolved, or derived into OUT/world.yaml from
  // --world or else the deployment's default world.
  try {
    ConditionOptions options{o.world, o.world_set, o.preset_name, o.vars, nullptr};
    options.deployment_world = [&o] {
      const auto probe = daemon::LoadDeploymentConfig(o.config_path);
      if (!probe.variables.count("world"))
        throw config::ConfigError(o.config_path + " declares no variable 'world'");
      return probe.variables.at("world");
    };
    s->condition = ResolveRunCondition(options, o.config_path, o.out_dir);
  } catch (const config::ConfigError& e) {
    return Refuse(e.what());
  }
  for (std::size_t i = o.vars.size(); i < s->condition.variables.size(); ++i) {
    const std::string& v = s->condition.variables[i];
    set_var(v.substr(0, v.find('=')), v.substr(v.find('=') + 1));
  }
  if (!o.scenario.empty()) set_var("scenario", o.scenario);
  // --controller decomposition = the paper's stack (NMPC + WBC, trotting); kinocentroidal = the paper's
  // baseline (Section IV-D: the kino-centroidal NMPC, the same WBC, the arm tracked by the joint PD of the
  // config's kinocentroidal.yaml); stand = the stand controller alone. Anything else names a
  // locomanip-<controller> program with the config's gait.
  if (o.controller == "decomposition") {
    set_default("controller", "wbc");
    set_default("gait", "trot");
  } else if (o.controller == "kinocentroidal") {
    set_default("controller", "wbc");
    set_default("gait", "trot");
    set_default("nmpc", "nmpc-kinocentroidal");
    const std::filesystem::path kino =
        std::filesystem::path(o.config_path).parent_path() / "kinocentroidal.yaml";
    set_default("arm_pd_config", std::filesystem::absolute(kino).string());
    // Used by --var wbc_model=locomotion only: the baseline plans no λ_int, its arm's weight is the wrench.
    set_default("arm_wrench", "gravity");
  } else if (o.controller == "stand") {
    set_default("controller", "stand");
    set_default("gait", "stand");
  } else if (!o.controller.empty()) {
    set_default("controller", o.controller);
  }
  if (o.seed >= 0) set_var("seed", std::to_string(o.seed));
  if (!o.record_video.empty()) set_var("video", o.record_video);
  if (!s->condition.world_file.empty()) set_var("world", s->condition.world_file);
  return true;
}

// The output folder (without an earlier run's artefacts) and the deployment with the run's variables.
bool LoadDeployment(const RunOptions& o, RunSetup* s) {
  std::filesystem::create_directories(o.out_dir);
  s->out_abs = std::filesystem::canonical(o.out_dir).string();
  // Artefacts of an earlier run in the same folder must not be mistaken for this run's (the world this run
  // derived is its own).
  for (const char* stale : {"sim_summary.json", "summary.json", "series.csv", "velocity.png",
                            "trajectory.png", "arm_tracking.png"})
    std::filesystem::remove(s->out_abs + "/" + stale);
  if (!s->condition.world_derived) std::filesystem::remove(s->out_abs + "/world.yaml");
  try {
    auto probe = daemon::LoadDeploymentConfig(o.config_path);
    if (probe.variables.count("out_dir")) {
      s->overrides["out_dir"] = s->out_abs;
      s->vars.push_back("out_dir=" + s->out_abs);
    }
    s->config = daemon::LoadDeploymentConfig(o.config_path, s->overrides);
  } catch (const config::ConfigError& e) {
    return Refuse(std::string("configuration error: ") + e.what());
  }
  const bool world_given = !s->condition.world_file.empty();
  if (world_given && !s->config.variables.count("world"))
    return Refuse("--world: " + o.config_path + " declares no variable 'world'");
  s->world_spec = s->condition.world;
  if (!world_given && s->config.variables.count("world")) {  // the deployment's default world
    try {
      s->world_spec = config::LoadWorld(s->config.variables.at("world"));
    } catch (const config::ConfigError& e) {
      return Refuse(std::string("configuration error: ") + e.what());
    }
  }
  s->stack = o.stack_override.empty() ? s->config.stack : o.stack_override;
  s->lockstep = o.clock.empty() ? s->config.clock == daemon::ClockKind::kLockstep : o.clock == "lockstep";
  return true;
}

// Forks the supervisor of the run's stack (its log in OUT/stack.log unless --verbose). Returns its pid.
pid_t StartSupervisor(const RunOptions& o, const RunSetup& s) {
  std::vector<std::string> sup_args{SelfDirectory() + "/locomanip-supervisor", "--config", o.config_path,
                                    "--stack", s.stack};
  if (!o.clock.empty()) sup_args.insert(sup_args.end(), {"--clock", o.clock});
  // On the lockstep clock the run may go many times faster than real time: the clock master itself stops time
  // at the end, so the run lasts exactly --duration simulated seconds.
  if (s.lockstep) {
    std::ostringstream stop;
    stop << o.duration;
    sup_args.insert(sup_args.end(), {"--lockstep-stop-at", stop.str()});
  }
  for (const auto& v : s.vars) sup_args.insert(sup_args.end(), {"--var", v});
  // The recorder is a process of the supervisor (daemon/supervisor/deployment_config.hpp AddRecorderProcess):
  // it starts with the stack, records from time 0 and finishes the file when the stack stops.
  if (!o.record.empty())
    sup_args.insert(sup_args.end(), {"--record", std::filesystem::absolute(o.record).string()});
  const std::string log_path = s.out_abs + "/stack.log";
  runtime::InstallStopSignalHandlers();
  const pid_t sup = ::fork();
  if (sup == 0) {
    if (!o.verbose) RedirectOutputToFile(log_path);
    ::signal(SIGINT, SIG_IGN);  // Ctrl-C is handled by `run`, which then stops the supervisor in order
    ExecOrExit127(sup_args);
  }
  std::fprintf(stderr, "locomanip run: %s, stack '%s', %s clock, %.1f s%s\n", o.config_path.c_str(),
               s.stack.c_str(), s.lockstep ? "lockstep" : "wall", o.duration,
               o.verbose ? "" : (", log " + log_path).c_str());
  return sup;
}

// How the run went, as the watch loop saw it.
struct RunOutcome {
  bool faulted = false, armed = false, aborted = false;
  std::string fault_reason, setup_error;
  StackSnapshot last;  // the final snapshot
  double elapsed = 0;  // run time: simulated on the lockstep clock
};

// Lockstep: simulated time reached the end when the master began its last instant; waits until every
// participant has finished that instant (asked for a later cycle), so the last instant is complete in the
// recording (--record) and in the outputs, whatever the machine's load.
void WaitForTheLastInstant(const std::string& stack) {
  for (int i = 0; i < 1000 && !runtime::StopRequested().load(); ++i) {
    int64_t now = 0;
    bool done = true;
    for (const auto& p : runtime::InspectLockstepClock(stack, &now, nullptr, nullptr))
      done &= p.evicted || p.next_due_ns > now;
    if (done) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

// Watches the stack until the run's time is up, a fault has been in the record for 2 s, the operator
// interrupts, or the set-up fails: arms it once it is in STANDBY, sends the scheduled kills, draws the
// progress line (a terminal: redrawn in place; a log file or pipe: one line every 5 s). `t_start`: the
// supervisor's start (wall, monotonic).
RunOutcome WatchRun(const RunOptions& o, RunSetup& s, pid_t sup, int64_t t_start) {
  RunOutcome r;
  int64_t run_start_clock = -1, last_clock_seen = -1;
  const bool tty = ::isatty(2) != 0;
  double last_progress_wall = -1e9, fault_wall = -1, last_clock_change_wall = 0;
  for (;;) {
    if (runtime::StopRequested().load()) {
      r.aborted = true;
      return r;
    }
    int status;
    if (::waitpid(sup, &status, WNOHANG) != 0) {
      r.setup_error = "the supervisor exited early; see " +
                      (o.verbose ? std::string("the log above") : s.out_abs + "/stack.log");
      return r;
    }
    r.last = TakeSnapshot(s.stack);
    const double wall = static_cast<double>(runtime::MonotonicNowNs() - t_start) / 1e9;
    if (!r.last.running) {
      if (wall > 15) {
        r.setup_error = "the supervisor did not publish its status within 15 s";
        return r;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    const auto mode = r.last.status.mode;
    if (mode == ipc::SafetyMode::kFault || mode == ipc::SafetyMode::kDamping ||
        mode == ipc::SafetyMode::kSettling) {
      if (!r.faulted) {
        std::fprintf(stderr, "\nlocomanip run: FAULT: %s\n", r.last.status.reason);
        fault_wall = wall;
        r.fault_reason = r.last.status.reason;
      }
      r.faulted = true;
    }
    // A fault ends the run (after 2 s of wall time, so the damping that follows is in the record).
    if (r.faulted && wall - fault_wall > 2.0) return r;
    if (s.lockstep && r.last.clock_now_ns != last_clock_seen) {
      last_clock_seen = r.last.clock_now_ns;
      last_clock_change_wall = wall;
    }
    if (mode == ipc::SafetyMode::kStandby && !r.armed && !o.no_arm && !r.faulted) {
      std::string msg;
      r.armed = SendOperator(s.stack, ipc::OperatorCommand::kArm, &msg);
      if (!r.armed) std::fprintf(stderr, "locomanip run: arm refused: %s\n", msg.c_str());
    }
    if (mode == ipc::SafetyMode::kArmed || mode == ipc::SafetyMode::kRunning) r.armed = true;
    // Lockstep: simulated time starts at 0 when the stack is armed, so the run's time is the clock itself.
    if (mode != ipc::SafetyMode::kStarting && run_start_clock < 0)
      run_start_clock = s.lockstep ? 0 : runtime::MonotonicNowNs();
    if (run_start_clock >= 0) {
      const int64_t now = s.lockstep ? r.last.clock_now_ns : runtime::MonotonicNowNs();
      r.elapsed = static_cast<double>(now - run_start_clock) / 1e9;
      if (s.lockstep) r.elapsed = std::min(r.elapsed, o.duration);
    }
    for (auto& k : s.kills)
      if (run_start_clock >= 0 && KillIfDue(k, r.elapsed, r.last))
        std::fprintf(stderr, "\nlocomanip run: --kill: SIGKILL to %s (pid %d) at t = %.2f s\n",
                     k.process.c_str(), k.pid, k.done_at_s);
    for (auto& p : s.stops) {
      if (run_start_clock < 0) break;
      if (StopIfDue(p, r.elapsed, r.last))
        std::fprintf(stderr, "\nlocomanip run: --stop: SIGSTOP to %s (pid %d) at t = %.2f s for %.3g s\n",
                     p.process.c_str(), p.pid, p.sent_at_s, p.for_s);
      if (ResumeIfDue(p, r.elapsed, r.last))
        std::fprintf(stderr, "\nlocomanip run: --stop: SIGCONT to %s (pid %d) at t = %.2f s\n",
                     p.process.c_str(), p.pid, p.resumed_at_s);
    }
    if (tty || wall - last_progress_wall >= 5.0) {
      int up = 0;
      for (const auto& p : r.last.processes)
        up += p.supervised.state == ipc::SupervisedState::kRunning ? 1 : 0;
      const double rate = wall > 0.1 ? r.elapsed / wall : 0;
      const double eta = rate > 0 ? (o.duration - r.elapsed) / rate : 0;
      std::fprintf(
          stderr, "%s  t = %6.2f / %.2f s  %-8s  %d/%zu processes running  %.1fx real time  ETA %4.0f s   %s",
          tty ? "\r" : "", r.elapsed, o.duration, ipc::ToString(mode), up, r.last.processes.size(), rate,
          std::max(0.0, eta), tty ? "" : "\n");
      last_progress_wall = wall;
    }
    if (r.elapsed >= o.duration) {
      if (s.lockstep) WaitForTheLastInstant(s.stack);
      return r;
    }
    if (s.lockstep && run_start_clock >= 0 && wall - last_clock_change_wall > 60.0 &&
        r.elapsed < o.duration) {
      r.setup_error = "simulated time has not advanced for 60 s (is the clock master waiting for something?)";
      return r;
    }
    if (wall > 15 + s.config.supervisor.startup_timeout_s && mode == ipc::SafetyMode::kStarting) {
      r.setup_error = "the stack did not leave STARTING";
      return r;
    }
    // A kill due within a second is sent on time: poll every millisecond until then (a lockstep run may go at
    // many times real time).
    bool kill_near = false;
    for (const auto& k : s.kills) kill_near |= !k.done && k.at_s - r.elapsed < 1.0;
    for (const auto& p : s.stops)
      kill_near |= (!p.sent && p.at_s - r.elapsed < 1.0) ||
                   (p.sent && !p.resumed && p.sent_at_s + p.for_s - r.elapsed < 1.0);
    std::this_thread::sleep_for(std::chrono::milliseconds(kill_near ? 1 : 100));
  }
}

// SIGTERM to the supervisor (it stops the stack in order), SIGKILL if it is not gone within 15 s.
void StopSupervisor(pid_t sup) {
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
}

// The run's own summary keys; the simulator's keys and the plots are added after them (ReportRun).
record::Json RunSummaryJson(const RunOptions& o, const RunSetup& s, const RunOutcome& r, double wall_s) {
  const StackSnapshot& last = r.last;
  JsonWriter j;
  j.BeginObject();
  j.Field("config", o.config_path);
  j.Field("stack", s.stack);
  j.Field("clock", s.lockstep ? "lockstep" : "wall");
  WriteWorldSummary(s.world_spec, j);
  j.Field("preset", s.condition.preset.name);
  j.Field("preset_file", s.condition.preset.source);
  j.Field("duration_s", o.duration);
  j.Field("ran_s", r.elapsed);
  j.Field("wall_time_s", wall_s);
  j.Field("faulted", r.faulted);
  j.Field("fault_reason", r.fault_reason);
  j.Field("aborted", r.aborted);
  j.Field("setup_error", r.setup_error);
  j.Field("final_mode", last.running ? ipc::ToString(last.status.mode) : "none");
  j.Key("kills").BeginArray();
  for (const auto& k : s.kills) {
    j.BeginObject();
    j.Field("process", k.process);
    j.Field("at_s", k.at_s);
    j.Field("sent", k.done);
    j.Field("sent_at_s", k.done_at_s);
    j.Field("pid", k.pid);
    j.EndObject();
  }
  j.EndArray();
  j.Key("stops").BeginArray();
  for (const auto& p : s.stops) {
    j.BeginObject();
    j.Field("process", p.process);
    j.Field("at_s", p.at_s);
    j.Field("for_s", p.for_s);
    j.Field("sent", p.sent);
    j.Field("sent_at_s", p.sent_at_s);
    j.Field("resumed_at_s", p.resumed_at_s);
    j.Field("pid", p.pid);
    j.EndObject();
  }
  j.EndArray();
  j.Key("processes").BeginObject();
  for (const auto& p : last.processes) {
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
  j.EndObject();
  return j.json();
}

// The console summary: the run, every process's rate and cycle times, the world, the evaluation, the plots.
void PrintRunSummary(const RunSetup& s, const RunOutcome& r, double wall_s, const record::Json& sim,
                     const std::vector<std::string>& plots) {
  const StackSnapshot& last = r.last;
  std::printf("\nsummary (%s clock): ran %.2f s in %.1f s wall, final mode %s%s\n",
              s.lockstep ? "lockstep" : "wall", r.elapsed, wall_s,
              last.running ? ipc::ToString(last.status.mode) : "none",
              r.faulted ? (", FAULT: " + r.fault_reason).c_str() : "");
  std::printf("%-16s %9s %10s %10s %10s %8s %4s\n", "process", "rate_hz", "p50_ms", "p99_ms", "max_ms",
              "misses", "rst");
  for (const auto& p : last.processes) {
    if (!p.has_health) {
      std::printf("%-16s %9s\n", p.supervised.name, ipc::ToString(p.supervised.state));
      continue;
    }
    std::printf("%-16s %9.1f %10.3f %10.3f %10.3f %8llu %4u\n", p.supervised.name,
                static_cast<double>(p.health.achieved_rate_hz), p.health.cycle_p50_us / 1e3,
                p.health.cycle_p99_us / 1e3, p.health.cycle_max_us / 1e3,
                static_cast<unsigned long long>(p.health.overruns), p.supervised.restarts);
  }
  std::printf("%s\n", DescribeWorld(s.world_spec).c_str());
  const Preset& preset = s.condition.preset;
  if (!preset.name.empty())
    std::printf("preset: %s (%s): %s\n", preset.name.c_str(), preset.source.c_str(),
                preset.description.c_str());
  if (sim.is_object()) PrintEvaluation(sim);
  for (const auto& png : plots) std::printf("plot: %s\n", png.c_str());
  if (!r.setup_error.empty()) std::printf("error: %s\n", r.setup_error.c_str());
}

// The summary with the simulator's ground-truth keys (distance, falls, ...: its flat sim_summary.json) and
// the plots of its series, on stdout, in OUT/summary.json and --summary-json. Returns the exit status.
int ReportRun(const RunOptions& o, const RunSetup& s, const RunOutcome& r, double wall_s) {
  record::Json summary = RunSummaryJson(o, s, r, wall_s);
  const std::string sim_summary = s.out_abs + "/sim_summary.json";
  std::string sim_text;
  record::Json sim;  // null without a simulator
  if (std::filesystem::exists(sim_summary)) {
    sim_text = ReadFile(sim_summary);
    std::string error;
    if (!record::ParseJson(sim_text, &sim, &error) || !sim.is_object()) {
      std::fprintf(stderr,
                   "locomanip run: warning: %s is not a JSON object (%s): its keys are not in the summary\n",
                   sim_summary.c_str(), error.empty() ? "not an object" : error.c_str());
      sim = nullptr;
    }
    for (auto m = sim.begin(); sim.is_object() && m != sim.end(); ++m) summary[m.key()] = *m;
  }
  const std::vector<std::string> plots = sim_text.empty() ? std::vector<std::string>{} : PlotRun(s.out_abs);
  summary["plots"] = plots;
  const std::string json = record::DumpJson(summary);
  PrintRunSummary(s, r, wall_s, sim, plots);
  std::ofstream(s.out_abs + "/summary.json") << json << "\n";
  if (!o.summary_json.empty()) {
    std::ofstream out(o.summary_json);
    if (!out) {
      std::fprintf(stderr, "locomanip run: cannot write %s\n", o.summary_json.c_str());
      return 2;
    }
    out << json << "\n";
  }
  if (!r.setup_error.empty()) return 2;
  return r.faulted || r.aborted ? 1 : 0;
}

}  // namespace

int RunCommand(std::vector<std::string> args) {
  CLI::App app{"locomanip run: bring up the stack, run it for a duration, summarise, stop"};
  RunOptions o;
  AddRunOptions(app, o);
  std::reverse(args.begin(), args.end());
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (o.config_path.empty()) o.config_path = FindDefaultConfig();
  RunSetup s;
  try {
    for (const auto& k : o.kill_texts) s.kills.push_back(ParseScheduledKill(k));
    for (const auto& p : o.stop_texts) s.stops.push_back(ParseScheduledStop(p));
  } catch (const std::invalid_argument& e) {
    Refuse(e.what());
    return 2;
  }
  if (!ComposeVariables(o, &s) || !LoadDeployment(o, &s)) return 2;
  const pid_t sup = StartSupervisor(o, s);
  const int64_t t_start = runtime::MonotonicNowNs();
  const RunOutcome r = WatchRun(o, s, sup, t_start);
  std::fprintf(stderr, "\n");
  // Nothing is left stopped: a stopped child would hold the supervisor's shutdown until its SIGKILL.
  for (auto& p : s.stops) ResumeIfDue(p, r.elapsed, r.last, /*force=*/true);
  StopSupervisor(sup);
  const double wall_s = static_cast<double>(runtime::MonotonicNowNs() - t_start) / 1e9;
  return ReportRun(o, s, r, wall_s);
}

}  // namespace locomanip::tools
