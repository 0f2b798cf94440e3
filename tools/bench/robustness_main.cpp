// locomanip-bench-robustness (`locomanip bench robustness`): runs robustness suites
// (config/robustness/*.yaml) on the whole stack, each trial one `locomanip run` on the lockstep clock with
// its own stack name, DDS domain and folder. A plain suite is one trial judged by its pass criteria; a
// bisection suite searches the largest value of one scenario parameter that passes, its trials one after
// another, while other searches and suites run in parallel (--jobs). Every trial appends one JSON line to
// OUT/trials.jsonl; --resume reuses them (the search is a pure function of the results, so it replays the
// same values); OUT/summary.json and OUT/report.md hold the results, the sibling locomanip-plot-robustness
// draws pass/fail against the parameter. config/robustness/README.md has the format and the results.
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "config/loader/config_node.hpp"
#include "daemon/runtime/clock.hpp"
#include "daemon/runtime/signals.hpp"
#include "ipc/segment.hpp"
#include "locomanip/version.hpp"
#include "tools/bench/campaign_process.hpp"
#include "tools/bench/robustness_results.hpp"
#include "tools/common/child_process.hpp"
#include "tools/common/json_writer.hpp"
#include "tools/common/preset.hpp"
#include "tools/common/world_option.hpp"

namespace fs = std::filesystem;
using namespace locomanip;
using namespace locomanip::tools::bench;

namespace {

constexpr const char* kProg = "locomanip bench robustness";

std::string G(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}

// A search or a plain suite with one controller: at most one trial running at a time.
struct Task {
  std::size_t suite = 0;
  std::string controller;
  bool running = false, done = false, errored = false;
  std::string error;
};

struct Job {
  std::size_t task = 0;
  std::string trial_id, run_dir_rel;
  double value = NAN;
  ChildRun child;
};

// The next trial of a task given every result so far: nullopt when the task is complete.
struct NextTrial {
  std::string id;
  double value = NAN;
};
std::optional<NextTrial> Next(const Suite& s, const std::string& controller, const std::vector<Trial>& all) {
  const std::vector<Trial> mine = TrialsOf(all, s, controller);
  if (!s.bisect) {
    for (const auto& t : mine)
      if (!t.bisect) return std::nullopt;
    return NextTrial{"run", NAN};
  }
  const BisectionState st = PlanBisection(*s.bisect, [&](double v) -> std::optional<bool> {
    const Trial* t = FindBisectTrial(mine, v);
    return t ? std::optional<bool>(t->pass) : std::nullopt;
  });
  if (st.done) return std::nullopt;
  char id[16];
  std::snprintf(id, sizeof(id), "b%02d", st.trials);
  return NextTrial{id, st.next_value};
}

std::vector<std::string> PlotRobustness(const std::string& out_dir) {
  const std::string program = SelfDirectory() + "/locomanip-plot-robustness";
  if (::access(program.c_str(), X_OK) != 0) {
    std::fprintf(stderr, "%s: warning: no plots: %s is missing\n", kProg, program.c_str());
    return {};
  }
  const pid_t pid = Launch({program, out_dir}, out_dir + "/plot.log");
  int status = 0;
  while (pid > 0 && ::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  if (rc == 3) {
    std::fprintf(stderr, "%s: warning: no plots: python3 matplotlib is not available (python3-matplotlib)\n",
                 kProg);
    return {};
  }
  std::vector<std::string> pngs;
  std::istringstream log(ReadFile(out_dir + "/plot.log"));
  for (std::string line; std::getline(log, line);)
    if (line.rfind("plot: ", 0) == 0) pngs.push_back(line.substr(6));
  if (rc != 0)
    std::fprintf(stderr, "%s: warning: locomanip-plot-robustness exited %d (see %s/plot.log)\n", kProg, rc,
                 out_dir.c_str());
  return pngs;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "locomanip bench robustness: robustness suites (config/robustness/*.yaml) on the whole stack: pass "
      "criteria and bisections of one scenario parameter (config/robustness/README.md)"};
  std::vector<std::string> suite_paths;
  std::string controller, out_dir = "out/bench-robustness", config_path, domains_text = "160:233",
                          stack_prefix;
  std::string locomanip_path, lock_dir = DefaultLockDir(), world = "realistic", preset_name;
  std::vector<std::string> world_set, extra_vars;
  int jobs = 1;
  double trial_timeout = 0;
  bool all = false, json = false, resume = false, no_plot = false, dry_run = false;
  app.add_option("suites", suite_paths, "suite files (config/robustness/<name>.yaml)");
  app.add_flag("--all", all, "every suite of <config dir>/robustness/*.yaml");
  app.add_option("--controller", controller,
                 "decomposition | kinocentroidal | both | any name `locomanip run --controller` accepts "
                 "(default: each suite's controllers)");
  app.add_option("--jobs,-j", jobs, "trials in parallel (each NMPC needs about one core)")
      ->check(CLI::Range(1, 64));
  app.add_option(
      "--out", out_dir,
      "output folder: trials.jsonl, summary.json, report.md, plots, <suite>/<controller>/<trial>/");
  app.add_flag("--json", json, "print the summary JSON on stdout (progress stays on stderr)");
  app.add_flag("--resume", resume,
               "continue in a folder that has results (reuse the trials of unchanged suites)");
  app.add_option("--config", config_path,
                 "deployment (default: config/sim.yaml); ${config_dir} = its folder");
  app.add_option("--world", world, "ideal | realistic | FILE: the world of every trial (default realistic)");
  app.add_option(
      "--preset", preset_name,
      "NAME|FILE: a named condition (config/presets/: paper): deployment variables and world keys, "
      "as defaults under --var and --world-set");
  app.add_option(
      "--world-set", world_set,
      "KEY.PATH=VALUE: change one key of every trial's world (compute.mode=none); the world is then "
      "OUT/world.yaml, named after every change; repeatable");
  app.add_option("--var", extra_vars,
                 "NAME=VALUE: a deployment variable for every trial (e.g. nmpc_iterations=60)");
  app.add_option("--dds-domains", domains_text,
                 "A:B: each trial takes the first free DDS domain A <= d < B (locks)");
  app.add_option("--lock-dir", lock_dir,
                 "where the DDS domain locks live (default /run/lock, else /tmp): host-wide");
  app.add_option("--stack-prefix", stack_prefix, "stack names PREFIX<n> (default: rb<pid>t)");
  app.add_option("--trial-timeout", trial_timeout,
                 "wall seconds before a trial is killed (default 60 x duration + 300)");
  app.add_option("--locomanip", locomanip_path,
                 "the locomanip front command (default: the sibling of this program)");
  app.add_flag("--no-plot", no_plot, "do not draw the plots");
  app.add_flag("--dry-run", dry_run, "validate the suites, list the first trial of each task, run nothing");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  int domain_first = 0, domain_last = 0;
  if (std::sscanf(domains_text.c_str(), "%d:%d", &domain_first, &domain_last) != 2 || domain_first < 0 ||
      domain_last <= domain_first || domain_first > kMaxDdsDomain) {
    std::fprintf(stderr, "%s: --dds-domains %s: expected A:B with 0 <= A < B, A <= %d\n", kProg,
                 domains_text.c_str(), kMaxDdsDomain);
    return 2;
  }
  if (config_path.empty()) config_path = FindDefaultConfig();
  if (!fs::exists(config_path)) {
    std::fprintf(stderr, "%s: deployment %s does not exist\n", kProg, config_path.c_str());
    return 2;
  }
  config_path = fs::canonical(config_path).string();
  const std::string config_dir = fs::path(config_path).parent_path().string();
  if (all) {
    std::vector<std::string> found;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(config_dir + "/robustness", ec))
      if (e.path().extension() == ".yaml") found.push_back(e.path().string());
    std::sort(found.begin(), found.end());
    suite_paths.insert(suite_paths.end(), found.begin(), found.end());
  }
  if (suite_paths.empty()) {
    std::fprintf(stderr, "%s: no suite: give suite files or --all (%s/robustness/*.yaml)\n", kProg,
                 config_dir.c_str());
    return 2;
  }
  std::vector<Suite> suites;
  int bad = 0;
  for (const auto& p : suite_paths) {
    try {
      Suite s = LoadSuite(p, config_dir);
      for (const auto& other : suites)
        if (other.name == s.name) {
          std::fprintf(stderr, "%s: %s: name %s is also the name of %s\n", kProg, p.c_str(), s.name.c_str(),
                       other.file.c_str());
          ++bad;
        }
      suites.push_back(std::move(s));
    } catch (const config::ConfigError& e) {
      std::fprintf(stderr, "%s: %s\n", kProg, e.what());
      ++bad;
    }
  }
  if (bad) return 2;

  // The controllers in report order: the selection's, in the order the suites name them.
  std::vector<std::string> controllers;
  std::vector<Task> tasks;
  for (std::size_t i = 0; i < suites.size(); ++i)
    for (const auto& c : SelectControllers(suites[i], controller)) {
      if (std::find(controllers.begin(), controllers.end(), c) == controllers.end()) controllers.push_back(c);
      tasks.push_back(Task{i, c});
    }
  if (tasks.empty()) {
    std::fprintf(stderr,
                 "%s: --controller %s: no suite lists it (their controllers: lists in the suite files)\n",
                 kProg, controller.c_str());
    return 2;
  }
  if (locomanip_path.empty()) locomanip_path = SelfDirectory() + "/locomanip";
  if (::access(locomanip_path.c_str(), X_OK) != 0) {
    std::fprintf(stderr, "%s: %s is missing (build the locomanip target)\n", kProg, locomanip_path.c_str());
    return 2;
  }
  if (stack_prefix.empty()) stack_prefix = "rb" + std::to_string(::getpid()) + "t";

  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) {
    std::fprintf(stderr, "%s: cannot create %s: %s\n", kProg, out_dir.c_str(), ec.message().c_str());
    return 2;
  }
  const std::string out_abs = fs::canonical(out_dir).string();

  // The condition every trial runs in: one world file (derived once, in OUT/world.yaml, when keys are set)
  // and the preset's variables. Both enter every suite's fingerprint, so a folder resumed under another
  // condition reruns its trials instead of reusing them.
  tools::Preset preset;
  std::string world_file, world_name;
  try {
    if (!preset_name.empty()) {
      preset = tools::LoadPreset(preset_name, config_path);
      tools::ApplyPresetDefaults(preset, &extra_vars, &world_set);
    }
    config::WorldSpec spec;
    world_file = tools::ResolveWorld(world, config_path, &spec);
    if (!world_set.empty())
      world_file = tools::DeriveWorld(world_file, world_set, out_abs + "/world.yaml", &spec);
    world_name = spec.name;
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "%s: %s\n", kProg, e.what());
    return 2;
  }
  static const std::set<std::string> kOwnVariables = {"teleop", "gait", "dds_domain", "controller", "world"};
  std::string condition = ReadFile(world_file);
  for (const auto& v : extra_vars) {
    const std::string name = v.substr(0, v.find('='));
    if (v.find('=') == std::string::npos || name.empty() || kOwnVariables.count(name)) {
      std::fprintf(stderr,
                   "%s: --var %s: expected NAME=VALUE with a deployment variable other than teleop, gait, "
                   "dds_domain, controller and world (this program sets those)\n",
                   kProg, v.c_str());
      return 2;
    }
    condition += '\0' + v;
  }
  for (Suite& s : suites) s.fingerprint = Fnv1aHex(s.fingerprint + '\0' + condition);

  const std::string trials_path = out_abs + "/trials.jsonl", errors_path = out_abs + "/errors.jsonl";
  std::vector<std::string> warnings;
  std::vector<Trial> results = ReadTrials(trials_path, &warnings);
  for (const auto& w : warnings) std::fprintf(stderr, "%s: warning: %s\n", kProg, w.c_str());
  if (!results.empty() && !resume && !dry_run) {
    std::fprintf(stderr, "%s: %s already holds %zu trials: --resume to continue there, or another --out\n",
                 kProg, trials_path.c_str(), results.size());
    return 2;
  }
  for (const Suite& s : suites) {
    std::size_t stale = 0;
    for (const auto& t : results) stale += t.suite == s.name && t.fingerprint != s.fingerprint;
    if (stale)
      std::fprintf(stderr, "%s: %s: %zu trials of other versions of its files are ignored (run again)\n",
                   kProg, s.name.c_str(), stale);
  }

  std::size_t planned = 0, done_before = 0;
  for (const Task& t : tasks) {
    const CellResult c = Summarize(suites[t.suite], t.controller, results);
    planned += static_cast<std::size_t>(c.trials_planned);
    done_before += static_cast<std::size_t>(c.complete ? c.trials_planned : c.trials);
  }
  std::fprintf(stderr,
               "%s: %zu suites, %zu tasks (suite x controller), about %zu trials, %zu already in %s, %d in "
               "parallel, DDS domains %d:%d (%s)\n",
               kProg, suites.size(), tasks.size(), planned, done_before, trials_path.c_str(), jobs,
               domain_first, domain_last, config_path.c_str());
  if (dry_run) {
    for (const Task& t : tasks) {
      const auto n = Next(suites[t.suite], t.controller, results);
      std::printf(
          "%s %s %s\n", suites[t.suite].name.c_str(), t.controller.c_str(),
          n ? (n->id + (std::isfinite(n->value) ? " value " + G(n->value) : "")).c_str() : "complete");
    }
    return 0;
  }

  runtime::InstallStopSignalHandlers();
  ProgressPrinter progress;
  const double t0 = NowS();
  std::vector<Job> running;
  std::size_t finished = 0, passed = 0, failed = 0, errors = 0, launches = 0;
  bool interrupted = false, forwarded = false, domain_wait_reported = false;
  const std::size_t remaining0 = planned - done_before;
  // Trials of a bisection are sequential, so the ETA is per finished trial at the achieved parallelism.
  auto print_status = [&](bool force) {
    progress.Status(CampaignStatusLine({finished, remaining0, passed, failed, errors, running.size(),
                                        /*total_is_estimate=*/true, "pass", "fail"},
                                       NowS() - t0),
                    force);
  };
  auto print_event = [&](const std::string& text) { progress.Event(text); };

  while (true) {
    if (runtime::StopRequested().load()) interrupted = true;
    if (interrupted && !forwarded) {
      forwarded = true;
      print_event(std::string(kProg) +
                  ": interrupted: stopping the running trials (not recorded; --resume continues)");
      for (auto& j : running) j.child.Terminate();
    }
    // Launch the next trial of every idle task, while slots are free.
    for (std::size_t ti = 0;
         !interrupted && ti < tasks.size() && running.size() < static_cast<std::size_t>(jobs); ++ti) {
      Task& task = tasks[ti];
      if (task.running || task.done) continue;
      const Suite& s = suites[task.suite];
      const auto next = Next(s, task.controller, results);
      if (!next) {
        task.done = true;
        continue;
      }
      Job j;
      int domain_fd = -1;
      const int domain = AcquireDomain(domain_first, domain_last, lock_dir, &domain_fd);
      if (domain < 0) {
        if (!domain_wait_reported)
          print_event(std::string(kProg) + ": no free DDS domain in " + domains_text + " (locks " + lock_dir +
                      "/locomanip-dds-domain-*.lock held by others); waiting");
        domain_wait_reported = true;
        break;
      }
      j.task = ti;
      j.trial_id = next->id;
      j.value = next->value;
      j.run_dir_rel = s.name + "/" + task.controller + "/" + next->id +
                      (std::isfinite(next->value) ? "_v" + G(next->value) : "");
      const std::string run_dir_abs = out_abs + "/" + j.run_dir_rel;
      ResetDirectory(run_dir_abs);  // before the trial's scenario file is written there
      std::string scenario = s.scenario;
      if (s.bisect) {
        // The trial's scenario: the suite's with the parameter set (the simulator validates it like any
        // other).
        scenario = run_dir_abs + "/scenario.yaml";
        try {
          std::ofstream(scenario) << "# " << s.scenario << " with " << s.bisect->parameter << " = "
                                  << G(j.value) << " (locomanip bench robustness, suite " << s.name << ")\n"
                                  << ScenarioWithParameter(ReadFile(s.scenario), s.bisect->path, j.value);
        } catch (const std::exception& e) {
          print_event(std::string(kProg) + ": " + s.name + ": cannot write the trial scenario: " + e.what());
          ::close(domain_fd);
          task.done = task.errored = true;
          continue;
        }
      }
      const std::string stack = stack_prefix + std::to_string(launches++);
      std::ostringstream d;
      d.precision(12);
      d << s.duration_s;
      std::vector<std::string> args{locomanip_path, "run",
                                    "--config",     config_path,
                                    "--scenario",   scenario,
                                    "--var",        "teleop=" + s.teleop,
                                    "--var",        "gait=" + s.gait,
                                    "--duration",   d.str(),
                                    "--controller", task.controller,
                                    "--out",        run_dir_abs,
                                    "--stack",      stack,
                                    "--var",        "dds_domain=" + std::to_string(domain),
                                    "--world",      world_file};
      for (const auto& v : extra_vars) args.insert(args.end(), {"--var", v});
      if (!j.child.Start(args, run_dir_abs, stack, domain, domain_fd)) {
        print_event(std::string(kProg) + ": fork failed: " + std::strerror(errno));
        interrupted = true;
        break;
      }
      task.running = true;
      running.push_back(std::move(j));
    }
    if (running.empty()) {
      bool idle = true;
      for (const Task& t : tasks) idle &= t.done;
      if (idle || interrupted) break;
    }

    for (std::size_t i = 0; i < running.size();) {
      Job& j = running[i];
      Task& task = tasks[j.task];
      const Suite& s = suites[task.suite];
      const double timeout = trial_timeout > 0 ? trial_timeout : 60 * s.duration_s + 300;
      int rc = -1;
      if (!j.child.Poll(timeout, &rc)) {
        ++i;
        continue;
      }
      const double wall = j.child.wall_s();
      const std::string& run_dir_abs = j.child.run_dir_abs();
      task.running = false;
      ++finished;
      std::string error;
      std::optional<Trial> t;
      if (interrupted) {
        error = "interrupted";
      } else if (j.child.timed_out()) {
        error = "killed after the trial timeout of " + Duration(timeout) + " (wall)";
      } else {
        // The criteria see one flat object: the simulator's keys (sim_summary.json) and `locomanip run`'s own
        // top-level keys (summary.json; read leniently and separately, because its merged copy of the
        // simulator's keys currently lands inside its unclosed "processes" object).
        std::string perr;
        const auto run = ParseFlatJson(ReadFile(run_dir_abs + "/summary.json"), &perr, /*lenient=*/true);
        const auto sim = ParseFlatJson(ReadFile(run_dir_abs + "/sim_summary.json"), &perr);
        FlatJson merged = sim ? *sim : FlatJson{};
        if (run)
          for (const auto& [k, v] : *run) merged[k] = v;
        t = JudgeTrial(s, task.controller, j.trial_id, j.value, merged, &error);
        if (!t && !run) error = "no summary.json (locomanip run exited " + std::to_string(rc) + ")";
      }
      std::string head = s.name + " " + task.controller + " " + j.trial_id;
      if (std::isfinite(j.value))
        head += " (" + s.bisect->parameter + " = " + G(j.value) + ", " + s.bisect->report_name + " " +
                G(j.value * s.bisect->report_scale) + ")";
      if (t) {
        t->run_dir = j.run_dir_rel;
        if (!std::isfinite(t->wall_time_s)) t->wall_time_s = wall;
        if (!AppendLine(trials_path, TrialToJson(*t))) {
          print_event(std::string(kProg) + ": cannot append to " + trials_path);
          interrupted = true;
        }
        results.push_back(*t);
        (t->pass ? passed : failed) += 1;
        print_event(head + ": " + (t->pass ? "pass" : "FAIL: " + t->failures) + " (" + Duration(wall) + ")");
      } else {
        ++errors;
        if (error != "interrupted") {
          tools::JsonWriter w;
          w.BeginObject();
          w.Field("suite", s.name);
          w.Field("controller", task.controller);
          w.Field("trial", j.trial_id);
          w.Field("value", j.value);
          w.Field("error", error);
          w.Field("exit_code", rc);
          w.Field("run_dir", j.run_dir_rel);
          w.Field("wall_time_s", wall);
          w.EndObject();
          AppendLine(errors_path, w.str());
          // The task stops here in this invocation (its next trial depends on this one); --resume retries it.
          task.done = task.errored = true;
          task.error = error;
        }
        print_event(head + ": ERROR (not a result; --resume runs it again): " + error + " (see " +
                    run_dir_abs + "/run.log, stack.log)");
      }
      running.erase(running.begin() + static_cast<std::ptrdiff_t>(i));
      print_status(true);
    }
    print_status(false);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  progress.Finish();

  const auto quoted = [](const std::string& s) {
    tools::JsonWriter w;
    w.Value(s);
    return w.str();
  };
  const auto quoted_list = [](const std::vector<std::string>& v) {
    tools::JsonWriter w;
    w.BeginArray();
    for (const auto& s : v) w.Value(s);
    w.EndArray();
    return w.str();
  };
  tools::JsonWriter errs;
  errs.BeginArray();
  for (const Task& t : tasks)
    if (t.errored) {
      errs.BeginObject();
      errs.Field("suite", suites[t.suite].name);
      errs.Field("controller", t.controller);
      errs.Field("error", t.error);
      errs.EndObject();
    }
  errs.EndArray();
  const std::string summary = RobustnessSummaryJson(suites, controllers, results,
                                                    {{"errors", errs.str()},
                                                     {"config", quoted(config_path)},
                                                     {"git_revision", quoted(kGitRevision)},
                                                     {"world", quoted(world_name)},
                                                     {"world_file", quoted(world_file)},
                                                     {"preset", quoted(preset.name)},
                                                     {"variables", quoted_list(extra_vars)}});
  const std::string note = "Generated by `locomanip bench robustness` (git " + std::string(kGitRevision) +
                           "), deployment " + config_path + ", world " + world_name +
                           (preset.name.empty() ? "" : ", preset " + preset.name) +
                           ", lockstep clock; one `locomanip run` per trial.";
  if (!WriteFileAtomic(out_abs + "/summary.json", summary + "\n") ||
      !WriteFileAtomic(out_abs + "/report.md",
                       RobustnessReportMarkdown(suites, controllers, results, note))) {
    std::fprintf(stderr, "%s: cannot write %s/summary.json or report.md\n", kProg, out_abs.c_str());
    return 2;
  }
  const std::vector<std::string> pngs =
      no_plot || results.empty() ? std::vector<std::string>{} : PlotRobustness(out_abs);
  if (json) {
    std::printf("%s\n", summary.c_str());
  } else {
    const std::string md = RobustnessReportMarkdown(suites, controllers, results, note);
    std::printf("\n%s\n", md.substr(0, md.find("\n## ")).c_str());
    std::printf("results: %s/summary.json, %s/report.md, %s\n", out_abs.c_str(), out_abs.c_str(),
                trials_path.c_str());
    for (const auto& p : pngs) std::printf("plot: %s\n", p.c_str());
  }
  if (interrupted) return 130;
  bool ok = true;
  for (const Task& t : tasks) {
    const CellResult c = Summarize(suites[t.suite], t.controller, results);
    ok &= c.complete && (c.bisect || c.pass);
  }
  return ok ? 0 : 1;
}
