// locomanip-bench-robustness (`locomanip bench robustness`): runs robustness suites
// (config/robustness/*.yaml) on the whole stack, each trial one `locomanip run` on the lockstep clock with
// its own stack name, DDS domain and folder. A plain suite is one trial judged by its pass criteria; a
// bisection suite searches the largest value of one scenario parameter that passes, its trials one after
// another, while other searches and suites run in parallel (--jobs). Every trial appends one JSON line to
// OUT/trials.jsonl; --resume reuses them (the search is a pure function of the results, so it replays the
// same values); OUT/summary.json and OUT/report.md hold the results, the sibling locomanip-plot-robustness
// draws pass/fail against the parameter. config/robustness/README.md has the format and the results. This
// file is the glue: options → a RobustnessCampaign (robustness_campaign.hpp) → the shared job loop
// (campaign_jobs.hpp) → the summary and the report.
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "config/loader/config_node.hpp"
#include "daemon/runtime/signals.hpp"
#include "locomanip/version.hpp"
#include "tools/bench/campaign_jobs.hpp"
#include "tools/bench/campaign_process.hpp"
#include "tools/bench/campaign_records.hpp"
#include "tools/bench/robustness_campaign.hpp"
#include "tools/bench/robustness_results.hpp"
#include "tools/common/json_writer.hpp"
#include "tools/common/run_condition.hpp"

namespace fs = std::filesystem;
using namespace locomanip;
using namespace locomanip::tools::bench;

namespace {

constexpr const char* kProg = "locomanip bench robustness";

// The variables every trial gets from its suite or from this program.
const tools::OwnVariables kOwnVariables{
    "bench robustness",
    {"teleop", "gait", "dds_domain", "controller", "world"},
    "the suite and the bench set teleop, gait, dds_domain, controller and world"};

// The command line, as given.
struct RobustnessOptions {
  std::vector<std::string> suite_paths;
  std::string controller, out_dir = "out/bench-robustness", config_path, domains_text = "160:233",
                          stack_prefix;
  std::string locomanip_path, lock_dir = DefaultLockDir(), world = "realistic", preset_name;
  std::vector<std::string> world_set, extra_vars;
  int jobs = 1;
  double trial_timeout = 0;
  bool all = false, json = false, resume = false, no_plot = false, dry_run = false;
  int domain_first = 0, domain_last = 0;  // parsed from domains_text
};

void AddOptions(CLI::App& app, RobustnessOptions& o) {
  app.add_option("suites", o.suite_paths, "suite files (config/robustness/<name>.yaml)");
  app.add_flag("--all", o.all, "every suite of <config dir>/robustness/*.yaml");
  app.add_option("--controller", o.controller,
                 "decomposition | kinocentroidal | both | any name `locomanip run --controller` accepts "
                 "(default: each suite's controllers)");
  app.add_option("--jobs,-j", o.jobs, "trials in parallel (each NMPC needs about one core)")
      ->check(CLI::Range(1, 64));
  app.add_option(
      "--out", o.out_dir,
      "output folder: trials.jsonl, summary.json, report.md, plots, <suite>/<controller>/<trial>/");
  app.add_flag("--json", o.json, "print the summary JSON on stdout (progress stays on stderr)");
  app.add_flag("--resume", o.resume,
               "continue in a folder that has results (reuse the trials of unchanged suites)");
  app.add_option("--config", o.config_path,
                 "deployment (default: config/sim.yaml); ${config_dir} = its folder");
  app.add_option("--world", o.world,
                 "ideal | realistic | FILE: the world of every trial (default realistic)");
  app.add_option(
      "--preset", o.preset_name,
      "NAME|FILE: a named condition (config/presets/: paper): deployment variables and world keys, "
      "as defaults under --var and --world-set");
  app.add_option(
      "--world-set", o.world_set,
      "KEY.PATH=VALUE: change one key of every trial's world (compute.mode=none); the world is then "
      "OUT/world.yaml, named after every change; repeatable");
  app.add_option("--var", o.extra_vars,
                 "NAME=VALUE: a deployment variable for every trial (e.g. nmpc_iterations=60)");
  app.add_option("--dds-domains", o.domains_text,
                 "A:B: each trial takes the first free DDS domain A <= d < B (locks)");
  app.add_option("--lock-dir", o.lock_dir,
                 "where the DDS domain locks live (default /run/lock, else /tmp): host-wide");
  app.add_option("--stack-prefix", o.stack_prefix, "stack names PREFIX<n> (default: rb<pid>t)");
  app.add_option("--trial-timeout", o.trial_timeout,
                 "wall seconds before a trial is killed (default 60 x duration + 300)");
  app.add_option("--locomanip", o.locomanip_path,
                 "the locomanip front command (default: the sibling of this program)");
  app.add_flag("--no-plot", o.no_plot, "do not draw the plots");
  app.add_flag("--dry-run", o.dry_run, "validate the suites, list the first trial of each task, run nothing");
}

// Fails with its message on stderr: the exit status 2 of a usage or suite error.
bool Refuse(const std::string& message) {
  std::fprintf(stderr, "%s: %s\n", kProg, message.c_str());
  return false;
}

// The DDS domains, the deployment and the suites (every broken one reported before refusing).
bool LoadSuites(RobustnessOptions& o, RobustnessCampaign* c) {
  if (std::sscanf(o.domains_text.c_str(), "%d:%d", &o.domain_first, &o.domain_last) != 2 ||
      o.domain_first < 0 || o.domain_last <= o.domain_first || o.domain_first > kMaxDdsDomain)
    return Refuse("--dds-domains " + o.domains_text +
                  ": expected A:B with 0 <= A < B, A <= " + std::to_string(kMaxDdsDomain));
  if (o.config_path.empty()) o.config_path = FindDefaultConfig();
  if (!fs::exists(o.config_path)) return Refuse("deployment " + o.config_path + " does not exist");
  o.config_path = c->config_path = fs::canonical(o.config_path).string();
  const std::string config_dir = fs::path(o.config_path).parent_path().string();
  if (o.all) {
    std::vector<std::string> found;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(config_dir + "/robustness", ec))
      if (e.path().extension() == ".yaml") found.push_back(e.path().string());
    std::sort(found.begin(), found.end());
    o.suite_paths.insert(o.suite_paths.end(), found.begin(), found.end());
  }
  if (o.suite_paths.empty())
    return Refuse("no suite: give suite files or --all (" + config_dir + "/robustness/*.yaml)");
  int bad = 0;
  for (const auto& p : o.suite_paths) {
    try {
      Suite s = LoadSuite(p, config_dir);
      for (const auto& other : c->suites)
        if (other.name == s.name)
          bad += !Refuse(p + ": name " + s.name + " is also the name of " + other.file);
      c->suites.push_back(std::move(s));
    } catch (const config::ConfigError& e) {
      bad += !Refuse(e.what());
    }
  }
  return bad == 0;
}

// The tasks (suite × controller) and the controllers in report order: the selection's, in the order the
// suites name them; the front command, the stack names and the limit.
bool PlanTasks(RobustnessOptions& o, RobustnessCampaign* c) {
  for (std::size_t i = 0; i < c->suites.size(); ++i)
    for (const auto& name : SelectControllers(c->suites[i], o.controller)) {
      if (std::find(c->controllers.begin(), c->controllers.end(), name) == c->controllers.end())
        c->controllers.push_back(name);
      c->tasks.push_back(Task{i, name});
    }
  if (c->tasks.empty())
    return Refuse("--controller " + o.controller +
                  ": no suite lists it (their controllers: lists in the suite files)");
  if (o.locomanip_path.empty()) o.locomanip_path = SelfDirectory() + "/locomanip";
  if (::access(o.locomanip_path.c_str(), X_OK) != 0)
    return Refuse(o.locomanip_path + " is missing (build the locomanip target)");
  c->locomanip_path = o.locomanip_path;
  c->stack_prefix = o.stack_prefix.empty() ? "rb" + std::to_string(::getpid()) + "t" : o.stack_prefix;
  c->trial_timeout_s = o.trial_timeout;
  return true;
}

// The condition every trial runs in: one world file (derived once, in OUT/world.yaml, when keys are set) and
// the preset's variables. Both enter every suite's fingerprint, so a folder resumed under another condition
// reruns its trials instead of reusing them.
bool ResolveCondition(const RobustnessOptions& o, RobustnessCampaign* c, tools::RunCondition* condition) {
  try {
    *condition = tools::ResolveRunCondition({o.world, o.world_set, o.preset_name, o.extra_vars, nullptr},
                                            o.config_path, c->out_abs);
  } catch (const config::ConfigError& e) {
    return Refuse(e.what());
  }
  c->variables = condition->variables;
  c->world_file = condition->world_file;
  std::string condition_text = ReadFile(c->world_file);
  for (const auto& v : c->variables) {
    if (const std::string why = tools::RefuseCampaignVariable(v, kOwnVariables, nullptr, o.config_path);
        !why.empty())
      return Refuse(why);
    condition_text += '\0' + v;
  }
  for (Suite& s : c->suites) s.fingerprint = Fnv1aHex(s.fingerprint + '\0' + condition_text);
  return true;
}

// The trials of the folder, refused without --resume; the stale ones (other versions of a suite) said.
bool ReadResults(const RobustnessOptions& o, const RobustnessCampaign& c, std::vector<Trial>* results) {
  std::vector<std::string> warnings;
  *results = ReadTrials(c.trials_path(), &warnings);
  for (const auto& w : warnings) std::fprintf(stderr, "%s: warning: %s\n", kProg, w.c_str());
  if (!results->empty() && !o.resume && !o.dry_run)
    return Refuse(c.trials_path() + " already holds " + std::to_string(results->size()) +
                  " trials: --resume to continue there, or another --out");
  for (const Suite& s : c.suites) {
    std::size_t stale = 0;
    for (const auto& t : *results) stale += t.suite == s.name && t.fingerprint != s.fingerprint;
    if (stale)
      std::fprintf(stderr, "%s: %s: %zu trials of other versions of its files are ignored (run again)\n",
                   kProg, s.name.c_str(), stale);
  }
  return true;
}

// summary.json, report.md, the plots and the console report. Returns the exit status.
int WriteResults(const RobustnessOptions& o, const RobustnessCampaign& c,
                 const tools::RunCondition& condition, const std::vector<Trial>& results, bool interrupted) {
  tools::JsonWriter errs;
  errs.BeginArray();
  for (const Task& t : c.tasks)
    if (t.errored) {
      errs.BeginObject();
      errs.Field("suite", c.suites[t.suite].name);
      errs.Field("controller", t.controller);
      errs.Field("error", t.error);
      errs.EndObject();
    }
  errs.EndArray();
  const std::string& world_name = condition.world.name;
  const std::string summary = RobustnessSummaryJson(c.suites, c.controllers, results,
                                                    {{"errors", errs.str()},
                                                     {"config", JsonQuoted(c.config_path)},
                                                     {"git_revision", JsonQuoted(kGitRevision)},
                                                     {"world", JsonQuoted(world_name)},
                                                     {"world_file", JsonQuoted(c.world_file)},
                                                     {"preset", JsonQuoted(condition.preset.name)},
                                                     {"variables", JsonStringArray(c.variables)}});
  const std::string note = "Generated by `locomanip bench robustness` (git " + std::string(kGitRevision) +
                           "), deployment " + c.config_path + ", world " + world_name +
                           (condition.preset.name.empty() ? "" : ", preset " + condition.preset.name) +
                           ", lockstep clock; one `locomanip run` per trial.";
  const std::string md = RobustnessReportMarkdown(c.suites, c.controllers, results, note);
  if (!WriteFileAtomic(c.out_abs + "/summary.json", summary + "\n") ||
      !WriteFileAtomic(c.out_abs + "/report.md", md)) {
    std::fprintf(stderr, "%s: cannot write %s/summary.json or report.md\n", kProg, c.out_abs.c_str());
    return 2;
  }
  std::vector<std::string> pngs;
  if (!o.no_plot && !results.empty()) {
    const int rc = RunSiblingPlot(kProg, "locomanip-plot-robustness", c.out_abs);
    std::istringstream log(rc == -1 || rc == 3 ? "" : ReadFile(c.out_abs + "/plot.log"));
    for (std::string line; std::getline(log, line);)
      if (line.rfind("plot: ", 0) == 0) pngs.push_back(line.substr(6));
    if (rc != 0 && rc != -1 && rc != 3)
      std::fprintf(stderr, "%s: warning: locomanip-plot-robustness exited %d (see %s/plot.log)\n", kProg, rc,
                   c.out_abs.c_str());
  }
  if (o.json) {
    std::printf("%s\n", summary.c_str());
  } else {
    std::printf("\n%s\n", md.substr(0, md.find("\n## ")).c_str());
    std::printf("results: %s/summary.json, %s/report.md, %s\n", c.out_abs.c_str(), c.out_abs.c_str(),
                c.trials_path().c_str());
    for (const auto& p : pngs) std::printf("plot: %s\n", p.c_str());
  }
  if (interrupted) return 130;
  bool ok = true;
  for (const Task& t : c.tasks) {
    const CellResult cell = Summarize(c.suites[t.suite], t.controller, results);
    ok &= cell.complete && (cell.bisect || cell.pass);
  }
  return ok ? 0 : 1;
}

// The plan on stderr (or each task's next trial on stdout with --dry-run), the trials, the results.
int RunCampaign(const RobustnessOptions& o, RobustnessCampaign& c, const tools::RunCondition& condition,
                std::vector<Trial>& results) {
  std::size_t planned = 0, done_before = 0;
  for (const Task& t : c.tasks) {
    const CellResult cell = Summarize(c.suites[t.suite], t.controller, results);
    planned += static_cast<std::size_t>(cell.trials_planned);
    done_before += static_cast<std::size_t>(cell.complete ? cell.trials_planned : cell.trials);
  }
  std::fprintf(stderr,
               "%s: %zu suites, %zu tasks (suite x controller), about %zu trials, %zu already in %s, %d in "
               "parallel, DDS domains %d:%d (%s)\n",
               kProg, c.suites.size(), c.tasks.size(), planned, done_before, c.trials_path().c_str(), o.jobs,
               o.domain_first, o.domain_last, c.config_path.c_str());
  if (o.dry_run) {
    for (const Task& t : c.tasks) {
      const auto n = NextTrialOf(c.suites[t.suite], t.controller, results);
      std::printf("%s %s %s\n", c.suites[t.suite].name.c_str(), t.controller.c_str(),
                  n ? (n->id + (std::isfinite(n->value) ? " value " + FormatValue(n->value) : "")).c_str()
                    : "complete");
    }
    return 0;
  }
  JobLoopOptions loop;
  loop.program = kProg;
  loop.jobs = static_cast<std::size_t>(o.jobs);
  loop.domain_first = o.domain_first;
  loop.domain_last = o.domain_last;
  loop.lock_dir = o.lock_dir;
  loop.domain_wait_message = std::string(kProg) + ": no free DDS domain in " + o.domains_text + " (locks " +
                             o.lock_dir + "/locomanip-dds-domain-*.lock held by others); waiting";
  loop.interrupt_message =
      std::string(kProg) + ": interrupted: stopping the running trials (not recorded; --resume continues)";
  // Trials of a bisection are sequential, so the ETA is per finished trial at the achieved parallelism.
  loop.counts = {0, planned - done_before, 0, 0, 0, 0, /*total_is_estimate=*/true, "pass", "fail"};
  runtime::InstallStopSignalHandlers();
  ProgressPrinter progress;
  RobustnessJobs jobs(c, results, kProg);
  const JobLoopResult result = RunJobs(jobs, loop, progress);
  return WriteResults(o, c, condition, results, result.interrupted);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "locomanip bench robustness: robustness suites (config/robustness/*.yaml) on the whole stack: pass "
      "criteria and bisections of one scenario parameter (config/robustness/README.md)"};
  RobustnessOptions o;
  AddOptions(app, o);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  RobustnessCampaign c;
  if (!LoadSuites(o, &c) || !PlanTasks(o, &c)) return 2;
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) {
    Refuse("cannot create " + o.out_dir + ": " + ec.message());
    return 2;
  }
  c.out_abs = fs::canonical(o.out_dir).string();
  tools::RunCondition condition;
  std::vector<Trial> results;
  if (!ResolveCondition(o, &c, &condition) || !ReadResults(o, c, &results)) return 2;
  return RunCampaign(o, c, condition, results);
}
