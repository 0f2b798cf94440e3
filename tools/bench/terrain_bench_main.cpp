// locomanip-bench-terrain (`locomanip bench terrain`): the paper's rough-terrain campaign. N seeded random
// block terrains (config/scenarios/trot_blocks.yaml with --seed), each one episode = one `locomanip run` on
// the lockstep clock, trotting at the scripted 0.5 m/s; success = 10 m along +x without a fall. Episodes run
// in parallel (--jobs), each with its own stack name, DDS domain and folder; results are appended one JSON
// line per episode to OUT/episodes.jsonl, so an interrupted campaign resumes where it stopped;
// OUT/summary.json has the success rate per controller, and the sibling locomanip-plot-terrain draws the Fig.
// 6 curve and the solve-time histogram. `merge DIR...` combines the folders of shards (--shard I/N) run
// anywhere; `compare A B` pairs the same episodes of two campaigns (terrain_compare_command.hpp). README.md
// has the method. This file is the glue: options → a TerrainCampaign (terrain_campaign.hpp) → the shared job
// loop (campaign_jobs.hpp) → the summary.
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>
#include <tuple>

#include "daemon/runtime/signals.hpp"
#include "daemon/supervisor/deployment_config.hpp"
#include "locomanip/version.hpp"
#include "tools/bench/campaign_jobs.hpp"
#include "tools/bench/campaign_process.hpp"
#include "tools/bench/campaign_records.hpp"
#include "tools/bench/episode_statistics.hpp"
#include "tools/bench/terrain_bench.hpp"
#include "tools/bench/terrain_campaign.hpp"
#include "tools/bench/terrain_compare_command.hpp"
#include "tools/common/json_writer.hpp"
#include "tools/common/run_condition.hpp"
#include "tools/common/scheduled_kill.hpp"

namespace fs = std::filesystem;
using namespace locomanip;
using namespace locomanip::tools::bench;

namespace {

constexpr const char* kProg = "locomanip bench terrain";

// The variables this program sets for every episode itself (its own options choose them).
const tools::OwnVariables kOwnVariables{
    "bench terrain",
    {"seed", "out_dir", "dds_domain", "teleop", "controller", "nmpc", "gait", "arm_pd_config", "world",
     "nmpc_cpus", "stack_cpus", "scenario", "initial_perturbation", "command_offset_s"},
    "use its own option"};

// The `name:` of a scenario YAML (top level), else the file's stem.
std::string ScenarioName(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("name:", 0) != 0) continue;
    std::string v = line.substr(5);
    const auto hash = v.find('#');
    if (hash != std::string::npos) v = v.substr(0, hash);
    v.erase(0, v.find_first_not_of(" \t\"'"));
    v.erase(v.find_last_not_of(" \t\r\"'") + 1);
    if (!v.empty()) return v;
  }
  return fs::path(path).stem().string();
}

// The campaign's plots: the sibling locomanip-plot-terrain. Returns the PNG paths written (warning on stderr
// The campaign's plots: the sibling locomanip-plot-terrain. Returns the PNG paths written (warning on stderr
// otherwise).
std::vector<std::string> Plot(const std::string& out_dir) {
  const int rc = RunSiblingPlot(kProg, "locomanip-plot-terrain", out_dir);
  if (rc == -1 || rc == 3) return {};
  if (rc != 0) {
    std::string first = ReadFile(out_dir + "/plot.log");
    first = first.substr(0, first.find('\n'));
    std::fprintf(stderr, "%s: warning: no plots: locomanip-plot-terrain exited %d: %s\n", kProg, rc,
                 first.c_str());
    return {};
  }
  std::vector<std::string> pngs;
  for (const char* name : {"success_vs_distance.png", "solve_time_hist.png"})
    if (fs::exists(out_dir + "/" + name)) pngs.push_back(out_dir + "/" + name);
  return pngs;
}

void PrintHuman(const CampaignSpec& spec, const std::vector<Episode>& episodes, const std::string& out_dir,
                const std::vector<std::string>& pngs) {
  std::vector<int64_t> seeds;
  std::vector<std::string> controllers;
  for (const auto& e : episodes) {
    seeds.push_back(e.seed);
    if (std::find(controllers.begin(), controllers.end(), e.controller) == controllers.end())
      controllers.push_back(e.controller);
  }
  std::printf(
      "\nterrain bench: %s, %zu episodes (seeds %s), %.1f s each, success = %.1f m along +x without a fall\n",
      spec.scenario.c_str(), episodes.size(), FormatSeeds(seeds).c_str(), spec.duration_s,
      spec.success_distance_m);
  std::printf("%-14s %8s %8s %8s  %-15s %5s %8s %12s %6s %6s  %s\n", "controller", "episodes", "success",
              "rate", "95% CI (Wilson)", "tilt", "low_base", "body_contact", "fault", "short",
              "nmpc solve ms p50/p99/max");
  for (const auto& name : controllers) {
    const auto s = Summarize(name, episodes, spec.success_distance_m);
    char ci[40];
    std::snprintf(ci, sizeof(ci), "[%.1f, %.1f] %%", 100 * s.ci95_low, 100 * s.ci95_high);
    std::printf("%-14s %8d %8d %6.1f %%  %-15s %5d %8d %12d %6d %6d  %.1f / %.1f / %.1f\n", name.c_str(),
                s.episodes, s.successes, 100 * s.success_rate, ci, s.failures.at("tilt"),
                s.failures.at("low_base"), s.failures.at("body_contact"), s.failures.at("fault"),
                s.failures.at("short"), s.nmpc_solve_ms_p50, s.nmpc_solve_ms_p99, s.nmpc_solve_ms_max);
  }
  for (const auto& name : controllers) {
    const SeedConsistency c = ConsistencyPerSeed(episodes, name);
    if (c.max_repeats > 1)
      std::printf(
          "%-14s per seed over up to %d perturbed repeats: %lld seeds, %lld always, %lld never, %lld mixed\n",
          name.c_str(), c.max_repeats, static_cast<long long>(c.seeds), static_cast<long long>(c.always),
          static_cast<long long>(c.never), static_cast<long long>(c.mixed));
  }
  if (controllers.size() == 2) {
    const PairedComparison p = ComparePaired(episodes, controllers[0], controllers[1]);
    std::printf(
        "paired (%lld (seed, repeat) pairs): both %lld, only %s %lld, only %s %lld, neither %lld; McNemar "
        "exact p = %.3g\n",
        static_cast<long long>(p.pairs), static_cast<long long>(p.both_succeeded), p.first.c_str(),
        static_cast<long long>(p.only_first), p.second.c_str(), static_cast<long long>(p.only_second),
        static_cast<long long>(p.both_failed), p.mcnemar_p);
  }
  for (const auto& e : episodes)
    if (!e.success)
      std::printf("  failed: %s seed %lld%s: %s\n", e.controller.c_str(), static_cast<long long>(e.seed),
                  RepeatSuffix(e.repeat, e.perturbation).c_str(), e.failure_reason.c_str());
  std::printf("summary: %s/summary.json, episodes: %s/episodes.jsonl\n", out_dir.c_str(), out_dir.c_str());
  for (const auto& p : pngs) std::printf("plot: %s\n", p.c_str());
}

// ---- run

// The command line of a campaign, as given.
struct TerrainOptions {
  std::string seeds_text = "0:200", controller = "decomposition", out_dir = "out/bench-terrain",
              shard_text = "0/1";
  std::string config_path, scenario_path, teleop_path, stack_prefix, locomanip_path,
      lock_dir = DefaultLockDir(), world = "realistic", clock = "lockstep", pin = "auto", preset_name,
      kill_text, stop_text;
  int jobs = 1, domain_base = 100, repeats = 1;
  double duration = 30, success_distance = 10, episode_timeout = 0;
  bool json = false, no_plot = false, dry_run = false;
  std::vector<std::string> extra_vars, world_set;
};

void AddRunOptions(CLI::App& app, TerrainOptions& o) {
  app.add_option("--seeds", o.seeds_text, "seeds: A:B (A <= seed < B), N, or a list A:B,C:D (default 0:200)");
  app.add_option("--controller", o.controller, "decomposition | kinocentroidal | both");
  app.add_option("--repeats", o.repeats,
                 "runs per seed; K > 1: each run with its own tiny seeded perturbation (initial pose +-1 mm, "
                 "+-0.2 deg; command onset +-5 ms), the same for every controller (paired)")
      ->check(CLI::Range(1, 100));
  app.add_option("--jobs,-j", o.jobs, "episodes in parallel (each NMPC needs about one core)")
      ->check(CLI::Range(1, 64));
  app.add_option("--out", o.out_dir, "campaign folder: episodes.jsonl, summary.json, runs/, plots");
  app.add_option("--duration", o.duration, "simulated seconds per episode")->check(CLI::PositiveNumber);
  app.add_option("--success-distance", o.success_distance, "metres along +x to reach without a fall")
      ->check(CLI::PositiveNumber);
  app.add_option("--shard", o.shard_text,
                 "I/N: run only the I-th (0-based) of N round-robin slices of the seeds");
  app.add_option("--config", o.config_path, "deployment (default: config/sim.yaml)");
  app.add_option("--world", o.world,
                 "ideal | realistic | FILE: the world of every episode (default realistic)");
  app.add_option(
         "--clock", o.clock,
         "lockstep (deterministic, parallel) | wall (real time, as on the robot: one episode at a time, "
         "on a quiet machine)")
      ->check(CLI::IsMember({"lockstep", "wall"}));
  app.add_option(
         "--pin", o.pin,
         "auto: on the wall clock the NMPC gets the last CPU to itself and the rest of the stack the "
         "others (the deployment's nmpc_cpus / stack_cpus variables), as on the robot; off: no affinity")
      ->check(CLI::IsMember({"auto", "off"}));
  app.add_option(
      "--preset", o.preset_name,
      "NAME|FILE: a named condition (config/presets/: paper): deployment variables and world keys, "
      "as defaults under --var and --world-set");
  app.add_option(
      "--world-set", o.world_set,
      "KEY.PATH=VALUE: change one key of every episode's world (compute.mode=none, "
      "actuators.arm.armature=[4,4,4,1]); the campaign's world is then OUT/world.yaml, named after "
      "every change; repeatable");
  app.add_option("--var", o.extra_vars,
                 "NAME=VALUE: a deployment variable for every episode (e.g. nmpc_iterations=60); each run's "
                 "command.txt records it");
  app.add_option(
      "--kill", o.kill_text,
      "PROCESS@T or PROCESS@T0:T1: each episode SIGKILLs PROCESS at T, or at a per-seed time spread "
      "over [T0, T1) (the fault campaign of an NMPC loss: --kill nmpc@6:20)");
  app.add_option(
      "--stop", o.stop_text,
      "PROCESS@T0:T1/D0:D1: each episode SIGSTOPs PROCESS at a per-seed time as --kill's and SIGCONTs it "
      "after a per-seed duration, log-uniform over [D0, D1) (the NMPC's stalls: --stop nmpc@6:20/0.1:5)");
  app.add_option("--scenario", o.scenario_path,
                 "scenario (default: <config dir>/scenarios/trot_blocks.yaml)");
  app.add_option("--teleop", o.teleop_path,
                 "reference script (default: the deployment's, teleop/trot_forward.yaml)");
  app.add_option("--dds-domain-base", o.domain_base,
                 "each episode takes the first free DDS domain from BASE on (lock files in --lock-dir)")
      ->check(CLI::Range(0, kMaxDdsDomain));
  app.add_option("--lock-dir", o.lock_dir,
                 "where the DDS domain locks live (default /run/lock, else /tmp): host-wide");
  app.add_option("--stack-prefix", o.stack_prefix, "stack names PREFIX<seed> (default: tb<pid>s)");
  app.add_option("--episode-timeout", o.episode_timeout,
                 "wall seconds before an episode is killed (default 60 x duration + 300)");
  app.add_option("--locomanip", o.locomanip_path,
                 "the locomanip front command (default: the sibling of this program)");
  app.add_flag("--json", o.json, "print the summary JSON on stdout (progress stays on stderr)");
  app.add_flag("--no-plot", o.no_plot, "do not draw the plots");
  app.add_flag("--dry-run", o.dry_run, "list the episodes that would run and exit");
}

// Fails with its message on stderr: the exit status 2 of a usage error.
bool Refuse(const std::string& message) {
  std::fprintf(stderr, "%s: %s\n", kProg, message.c_str());
  return false;
}

// An existing file, made canonical in place.
bool CanonicalFile(std::string* path, const std::string& what) {
  if (!fs::exists(*path)) return Refuse(what + " " + *path + " does not exist");
  *path = fs::canonical(*path).string();
  return true;
}

// The controllers, the seeds of this shard and the input files.
bool ResolveInputs(TerrainOptions& o, TerrainCampaign* c, std::vector<int64_t>* all_seeds) {
  if (o.controller != "decomposition" && o.controller != "kinocentroidal" && o.controller != "both")
    return Refuse("--controller " + o.controller + ": expected decomposition, kinocentroidal or both");
  c->controllers = o.controller == "both" ? std::vector<std::string>{"decomposition", "kinocentroidal"}
                                          : std::vector<std::string>{o.controller};
  try {
    *all_seeds = ParseSeeds(o.seeds_text);
    c->seeds = ShardSeeds(*all_seeds, ParseShard(o.shard_text));
  } catch (const std::invalid_argument& e) {
    return Refuse(e.what());
  }
  if (o.config_path.empty()) o.config_path = FindDefaultConfig();
  if (!CanonicalFile(&o.config_path, "deployment")) return false;
  if (o.scenario_path.empty())
    o.scenario_path = (fs::path(o.config_path).parent_path() / "scenarios/trot_blocks.yaml").string();
  if (!CanonicalFile(&o.scenario_path, "scenario")) return false;
  if (!o.teleop_path.empty() && !CanonicalFile(&o.teleop_path, "teleop script")) return false;
  c->config_path = o.config_path;
  c->scenario_path = o.scenario_path;
  c->teleop_path = o.teleop_path;
  c->repeats = o.repeats;
  return true;
}

// What the deployment declares against what the options ask of it; the condition (preset, variables,
// world, derived into OUT/world.yaml when keys are set).
bool CheckDeployment(const TerrainOptions& o, TerrainCampaign* c, tools::RunCondition* condition,
                     bool* has_pin_vars) {
  try {
    const auto probe = daemon::LoadDeploymentConfig(o.config_path);
    // The preset's variables go under the explicit ones (which win), and through the same checks.
    *condition = tools::ResolveRunCondition({o.world, o.world_set, o.preset_name, o.extra_vars, nullptr},
                                            o.config_path, o.out_dir);
    for (const std::string& v : condition->variables)
      if (const std::string why =
              tools::RefuseCampaignVariable(v, kOwnVariables, &probe.variables, o.config_path);
          !why.empty())
        return Refuse(why);
    c->variables = condition->variables;
    c->world_file = condition->world_file;
    c->lock_domains = probe.variables.count("dds_domain") != 0;
    *has_pin_vars = probe.variables.count("nmpc_cpus") != 0 && probe.variables.count("stack_cpus") != 0;
    if (!o.kill_text.empty()) c->kill = tools::ParseKillSpec(o.kill_text);
    if (!o.stop_text.empty()) c->stop = tools::ParseStopSpec(o.stop_text);
    if (o.repeats > 1 && (probe.variables.count("initial_perturbation") == 0 ||
                          probe.variables.count("command_offset_s") == 0))
      return Refuse(
          "--repeats " + std::to_string(o.repeats) + ": the deployment " + o.config_path +
          " has no variables 'initial_perturbation' and 'command_offset_s' (config/sim.yaml declares "
          "them)");
    if (!o.teleop_path.empty() && probe.variables.count("teleop") == 0)
      return Refuse("--teleop: the deployment " + o.config_path + " has no variable 'teleop'");
  } catch (const std::exception& e) {
    return Refuse(e.what());
  }
  return true;
}

// How the episodes run: parallelism, CPU pinning on the wall clock, the front command, names and limits.
bool ChooseExecution(TerrainOptions& o, bool has_pin_vars, TerrainCampaign* c) {
  if (o.clock == "wall" && o.jobs > 1) {
    // Parallel wall-clock episodes share the cores and change each other's timing: that is not the robot.
    std::fprintf(stderr, "%s: --clock wall runs one episode at a time (--jobs %d ignored)\n", kProg, o.jobs);
    o.jobs = 1;
  }
  // Wall clock, one episode at a time: the NMPC alone on the last CPU, everything else (the simulator
  // included) on the others. Unpinned, the simulator shared the NMPC's core in some runs and the baseline
  // lost Ipopt iterations to it (tools/bench/README.md, "The baseline on the wall clock after the fixes").
  const unsigned cpus = std::thread::hardware_concurrency();
  if (o.clock == "wall" && o.pin == "auto" && has_pin_vars && cpus >= 2) {
    std::string stack_cpus;
    for (unsigned cpu = 0; cpu + 1 < cpus; ++cpu) stack_cpus += (cpu ? "," : "") + std::to_string(cpu);
    c->pin_args = {"--var", "nmpc_cpus=" + std::to_string(cpus - 1), "--var", "stack_cpus=" + stack_cpus};
    std::fprintf(
        stderr,
        "%s: wall clock: the NMPC pinned to CPU %u, the rest of the stack to CPU %s (--pin off: none)\n",
        kProg, cpus - 1, stack_cpus.c_str());
  } else if (o.clock == "wall" && o.pin == "auto") {
    std::fprintf(stderr, "%s: wall clock unpinned: %s\n", kProg,
                 cpus < 2 ? "one CPU" : "the deployment declares no nmpc_cpus / stack_cpus variables");
  }
  if (!c->lock_domains && o.jobs > 1)
    return Refuse("--jobs " + std::to_string(o.jobs) +
                  " needs one DDS domain per episode, but the deployment " + o.config_path +
                  " has no variable 'dds_domain' (config/sim.yaml declares it)");
  if (o.locomanip_path.empty()) o.locomanip_path = SelfDirectory() + "/locomanip";
  if (::access(o.locomanip_path.c_str(), X_OK) != 0)
    return Refuse(o.locomanip_path + " is missing (build the locomanip target)");
  c->locomanip_path = o.locomanip_path;
  c->stack_prefix = o.stack_prefix.empty() ? "tb" + std::to_string(::getpid()) + "s" : o.stack_prefix;
  c->episode_timeout_s = o.episode_timeout > 0 ? o.episode_timeout : 60 * o.duration + 300;
  c->domain_base = o.domain_base;
  return true;
}

// The summary of every episode of the folder (earlier invocations included), the plots and the console
// report. Returns the exit status.
int WriteSummary(const TerrainOptions& o, const TerrainCampaign& c, const tools::RunCondition& condition,
                 bool interrupted) {
  std::vector<std::string> warnings;
  const std::vector<Episode> all = ReadEpisodes(c.episodes_path(), &warnings);
  const std::vector<int64_t> missing = MissingSeeds(c, all);
  const std::string summary = SummaryJson(c.spec, all,
                                          {{"requested_seeds", JsonQuoted(FormatSeeds(c.seeds))},
                                           {"shard", JsonQuoted(o.shard_text)},
                                           {"repeats", std::to_string(c.repeats)},
                                           {"preset", JsonQuoted(condition.preset.name)},
                                           {"variables", JsonStringArray(c.variables)},
                                           {"world_set", JsonStringArray(condition.world_set)},
                                           {"missing_seeds", JsonQuoted(FormatSeeds(missing))},
                                           {"config", JsonQuoted(c.config_path)},
                                           {"git_revision", JsonQuoted(kGitRevision)},
                                           {"scenario_file", JsonQuoted(c.scenario_path)}});
  if (!WriteFileAtomic(c.out_abs + "/summary.json", summary + "\n")) {
    std::fprintf(stderr, "%s: cannot write %s/summary.json\n", kProg, c.out_abs.c_str());
    return 2;
  }
  const std::vector<std::string> pngs =
      o.no_plot || all.empty() ? std::vector<std::string>{} : Plot(c.out_abs);
  if (o.json)
    std::printf("%s\n", summary.c_str());
  else
    PrintHuman(c.spec, all, c.out_abs, pngs);
  if (interrupted) return 130;
  if (!missing.empty()) {
    std::fprintf(stderr,
                 "%s: %zu requested episodes have no result (errors: %s); run the same command again\n",
                 kProg, missing.size(), c.errors_path().c_str());
    return 1;
  }
  return 0;
}

// Resume, the plan on stderr (or on stdout with --dry-run), the episodes, the summary.
int RunCampaign(const TerrainOptions& o, const std::vector<int64_t>& all_seeds, const TerrainCampaign& c,
                const tools::RunCondition& condition) {
  std::vector<std::string> warnings;
  const std::vector<Episode> existing = ReadEpisodes(c.episodes_path(), &warnings);
  for (const auto& w : warnings) std::fprintf(stderr, "%s: warning: %s\n", kProg, w.c_str());
  std::string error;
  const auto todo = EpisodesToRun(c, existing, &error);
  if (!todo) {
    Refuse(error);
    return 2;
  }
  const std::size_t planned = c.seeds.size() * c.controllers.size() * static_cast<std::size_t>(c.repeats);
  std::fprintf(
      stderr,
      "%s: %s, seeds %s%s%s: %zu episodes, %zu already in %s, %zu to run, %d in parallel, %.1f s each "
      "(%s)\n",
      kProg, c.spec.scenario.c_str(), FormatSeeds(c.seeds).c_str(),
      ParseShard(o.shard_text).count > 1
          ? (" (shard " + o.shard_text + " of " + FormatSeeds(all_seeds) + ")").c_str()
          : "",
      c.repeats > 1 ? (" x " + std::to_string(c.repeats) + " perturbed repeats").c_str() : "", planned,
      planned - todo->size(), c.episodes_path().c_str(), todo->size(), o.jobs, c.spec.duration_s,
      c.config_path.c_str());
  if (o.dry_run) {
    for (const auto& [controller, seed, repeat] : *todo)
      std::printf("%s %lld%s\n", controller.c_str(), static_cast<long long>(seed),
                  RepeatSuffix(repeat, ExpectedPerturbation(seed, repeat, c.repeats)).c_str());
    return 0;
  }
  JobLoopOptions loop;
  loop.program = kProg;
  loop.jobs = static_cast<std::size_t>(o.jobs);
  loop.lock_domains = c.lock_domains;
  loop.domain_first = c.domain_base;
  loop.domain_last = kMaxDdsDomain + 1;
  loop.lock_dir = o.lock_dir;
  loop.domain_wait_message = std::string(kProg) + ": no free DDS domain in [" +
                             std::to_string(c.domain_base) + ", " + std::to_string(kMaxDdsDomain) +
                             "] (locks " + o.lock_dir +
                             "/locomanip-dds-domain-*.lock held by other episodes); waiting";
  loop.interrupt_message = std::string(kProg) +
                           ": interrupted: stopping the running episodes (they are not recorded; a second "
                           "invocation resumes)";
  loop.counts.total = todo->size();
  runtime::InstallStopSignalHandlers();
  ProgressPrinter progress;
  TerrainJobs jobs(c, *todo, kProg);
  const JobLoopResult result = RunJobs(jobs, loop, progress);
  return WriteSummary(o, c, condition, result.interrupted);
}

int RunMain(int argc, char** argv) {
  CLI::App app{
      "locomanip bench terrain: success rate on N seeded random block terrains (the paper's Fig. 6).\n"
      "  locomanip bench terrain merge DIR... [--out DIR] [--json]: combine result folders\n"
      "  locomanip bench terrain compare A B [--json] [--out FILE]: the same episodes in two campaigns, "
      "paired"};
  TerrainOptions o;
  AddRunOptions(app, o);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  TerrainCampaign c;
  std::vector<int64_t> all_seeds;
  tools::RunCondition condition;
  bool has_pin_vars = false;
  if (!ResolveInputs(o, &c, &all_seeds) || !CheckDeployment(o, &c, &condition, &has_pin_vars) ||
      !ChooseExecution(o, has_pin_vars, &c))
    return 2;
  c.spec.scenario = ScenarioName(c.scenario_path);
  c.spec.duration_s = o.duration;
  c.spec.success_distance_m = o.success_distance;
  c.spec.clock = o.clock;
  if (c.kill) c.spec.killed_process = c.kill->process;
  // A stopped process may be killed and restarted by the supervisor's wall-clock hang check: expected too.
  if (c.stop) c.spec.killed_process = c.stop->when.process;
  // The world: a preset name, or a file whose `name` the episodes carry (campaigns default to the realistic
  // one), or its variation derived into OUT/world.yaml: a folder of one variation refuses another's episodes.
  c.spec.world = condition.world.name;
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) {
    Refuse("cannot create " + o.out_dir + ": " + ec.message());
    return 2;
  }
  c.out_abs = fs::canonical(o.out_dir).string();
  return RunCampaign(o, all_seeds, c, condition);
}

// ---- merge

int MergeMain(int argc, char** argv) {
  CLI::App app{"locomanip bench terrain merge: combine the result folders of shards into one campaign"};
  std::vector<std::string> dirs;
  std::string out_dir = "out/bench-terrain-merged";
  bool json = false, no_plot = false;
  app.add_option("dirs", dirs, "result folders (each with episodes.jsonl)")->required();
  app.add_option("--out", out_dir, "merged folder: episodes.jsonl, summary.json, plots");
  app.add_flag("--json", json, "print the summary JSON on stdout");
  app.add_flag("--no-plot", no_plot, "do not draw the plots");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  const std::string out_abs = fs::weakly_canonical(out_dir).string();
  std::vector<Episode> all;
  std::map<std::tuple<std::string, int64_t, int>, std::pair<std::string, std::string>>
      seen;  // → (dir, distance text)
  int duplicates = 0;
  for (const auto& d : dirs) {
    const std::string path = d + "/episodes.jsonl";
    if (!fs::exists(path)) {
      std::fprintf(stderr, "%s merge: %s does not exist\n", kProg, path.c_str());
      return 2;
    }
    std::vector<std::string> warnings;
    const auto eps = ReadEpisodes(path, &warnings);
    for (const auto& w : warnings) std::fprintf(stderr, "%s merge: warning: %s\n", kProg, w.c_str());
    const std::string dir_abs = fs::weakly_canonical(d).string();
    for (Episode e : eps) {
      const auto key = std::make_tuple(e.controller, e.seed, e.repeat);
      if (auto it = seen.find(key); it != seen.end()) {
        ++duplicates;
        if (it->second.second != e.distance_text)
          std::fprintf(stderr,
                       "%s merge: warning: %s seed %lld: %s has distance %s m, %s has %s m; kept the first\n",
                       kProg, e.controller.c_str(), static_cast<long long>(e.seed), it->second.first.c_str(),
                       it->second.second.c_str(), d.c_str(), e.distance_text.c_str());
        continue;
      }
      if (!all.empty() && (e.scenario != all[0].scenario || e.world != all[0].world ||
                           e.clock != all[0].clock || std::fabs(e.duration_s - all[0].duration_s) > 1e-9 ||
                           std::fabs(e.success_distance_m - all[0].success_distance_m) > 1e-9)) {
        std::fprintf(
            stderr,
            "%s merge: %s seed %lld is from another campaign (%s, %.3g s, %.3g m; the first folder: %s, "
            "%.3g s, %.3g m)\n",
            kProg, path.c_str(), static_cast<long long>(e.seed), e.scenario.c_str(), e.duration_s,
            e.success_distance_m, all[0].scenario.c_str(), all[0].duration_s, all[0].success_distance_m);
        return 2;
      }
      seen[key] = {d, e.distance_text};
      if (!e.run_dir.empty())
        e.run_dir = fs::path(dir_abs + "/" + e.run_dir).lexically_relative(out_abs).string();
      all.push_back(e);
    }
  }
  if (all.empty()) {
    std::fprintf(stderr, "%s merge: no episodes in %zu folders\n", kProg, dirs.size());
    return 2;
  }
  std::sort(all.begin(), all.end(), [](const Episode& a, const Episode& b) {
    return std::tie(a.controller, a.seed, a.repeat) < std::tie(b.controller, b.seed, b.repeat);
  });
  std::string lines;
  for (const auto& e : all) lines += EpisodeToJson(e) + "\n";
  if (!WriteFileAtomic(out_abs + "/episodes.jsonl", lines)) {
    std::fprintf(stderr, "%s merge: cannot write %s/episodes.jsonl\n", kProg, out_abs.c_str());
    return 2;
  }
  CampaignSpec spec{all[0].scenario, all[0].duration_s, all[0].success_distance_m, all[0].world,
                    all[0].clock};
  tools::JsonWriter src;
  src.BeginArray();
  for (const auto& d : dirs) src.Value(fs::weakly_canonical(d).string());
  src.EndArray();
  const std::string summary =
      SummaryJson(spec, all, {{"merged_from", src.str()}, {"duplicates", std::to_string(duplicates)}});
  if (!WriteFileAtomic(out_abs + "/summary.json", summary + "\n")) {
    std::fprintf(stderr, "%s merge: cannot write %s/summary.json\n", kProg, out_abs.c_str());
    return 2;
  }
  const std::vector<std::string> pngs = no_plot ? std::vector<std::string>{} : Plot(out_abs);
  if (json)
    std::printf("%s\n", summary.c_str());
  else
    PrintHuman(spec, all, out_abs, pngs);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "merge") == 0) return MergeMain(argc - 1, argv + 1);
  if (argc >= 2 && std::strcmp(argv[1], "compare") == 0) return CompareCommand(argc - 1, argv + 1);
  return RunMain(argc, argv);
}
