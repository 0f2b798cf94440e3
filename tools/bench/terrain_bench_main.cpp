// locomanip-bench-terrain (`locomanip bench terrain`): the paper's rough-terrain campaign. N seeded random
// block terrains (config/scenarios/trot_blocks.yaml with --seed), each one episode = one `locomanip run` on
// the lockstep clock, trotting at the scripted 0.5 m/s; success = 10 m along +x without a fall. Episodes run
// in parallel (--jobs), each with its own stack name, DDS domain and folder; results are appended one JSON
// line per episode to OUT/episodes.jsonl, so an interrupted campaign resumes where it stopped;
// OUT/summary.json has the success rate per controller, and the sibling locomanip-plot-terrain draws the Fig.
// 6 curve and the solve-time histogram. `merge DIR...` combines the folders of shards (--shard I/N) run
// anywhere. README.md has the method.
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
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
#include <map>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>

#include "config/loader/config_node.hpp"
#include "daemon/runtime/clock.hpp"
#include "daemon/runtime/signals.hpp"
#include "daemon/supervisor/deployment_config.hpp"
#include "ipc/segment.hpp"
#include "locomanip/version.hpp"
#include "tools/bench/campaign_process.hpp"
#include "tools/bench/episode_statistics.hpp"
#include "tools/bench/terrain_bench.hpp"
#include "tools/common/child_process.hpp"
#include "tools/common/json_writer.hpp"
#include "tools/common/preset.hpp"
#include "tools/common/scheduled_kill.hpp"
#include "tools/common/world_option.hpp"

namespace fs = std::filesystem;
using namespace locomanip;
using namespace locomanip::tools::bench;

namespace {

constexpr const char* kProg = "locomanip bench terrain";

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
// otherwise).
std::vector<std::string> Plot(const std::string& out_dir) {
  const std::string program = SelfDirectory() + "/locomanip-plot-terrain";
  if (::access(program.c_str(), X_OK) != 0) {
    std::fprintf(stderr, "%s: warning: no plots: %s is missing\n", kProg, program.c_str());
    return {};
  }
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string log = out_dir + "/plot.log";
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
    }
    ::execl(program.c_str(), program.c_str(), out_dir.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  if (rc == 3) {
    std::fprintf(stderr, "%s: warning: no plots: python3 matplotlib is not available (python3-matplotlib)\n",
                 kProg);
    return {};
  }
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

// " repeat R" for a perturbed repeat (or any repeat but 0), "" for a campaign without repeats.
std::string RepeatSuffix(int repeat, const std::string& perturbation) {
  return repeat == 0 && perturbation.empty() ? "" : " repeat " + std::to_string(repeat);
}

// The perturbation repeat `repeat` of `seed` has in a campaign of `repeats` per seed: none for a campaign of
// one (the seed's nominal start, every campaign before repeats existed), else the seeded draw.
std::string ExpectedPerturbation(int64_t seed, int repeat, int repeats) {
  return repeats > 1 || repeat > 0 ? DrawPerturbation(seed, repeat).Describe() : std::string();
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

// ---- one episode as a child process

struct Job {
  int64_t seed = 0;
  int repeat = 0;
  std::string controller, run_dir_rel, perturbation;
  ChildRun child;
};

std::vector<std::string> ControllerRunArgs(const std::string& controller) {
  if (controller == "decomposition") return {"--controller", "decomposition"};
  if (controller == "kinocentroidal") return {"--controller", "kinocentroidal"};
  return {};
}

// ---- run

int RunMain(int argc, char** argv) {
  CLI::App app{
      "locomanip bench terrain: success rate on N seeded random block terrains (the paper's Fig. 6).\n"
      "  locomanip bench terrain merge DIR... [--out DIR] [--json]: combine result folders"};
  std::string seeds_text = "0:200", controller = "decomposition", out_dir = "out/bench-terrain",
              shard_text = "0/1";
  std::string config_path, scenario_path, teleop_path, stack_prefix, locomanip_path,
      lock_dir = DefaultLockDir(), world = "realistic", clock = "lockstep";
  int jobs = 1, domain_base = 100, repeats = 1;
  double duration = 30, success_distance = 10, episode_timeout = 0;
  bool json = false, no_plot = false, dry_run = false;
  std::string pin = "auto";
  std::vector<std::string> extra_vars, world_set;
  std::string preset_name;
  app.add_option("--seeds", seeds_text, "seeds: A:B (A <= seed < B), N, or a list A:B,C:D (default 0:200)");
  app.add_option("--controller", controller, "decomposition | kinocentroidal | both");
  app.add_option("--repeats", repeats,
                 "runs per seed; K > 1: each run with its own tiny seeded perturbation (initial pose +-1 mm, "
                 "+-0.2 deg; command onset +-5 ms), the same for every controller (paired)")
      ->check(CLI::Range(1, 100));
  app.add_option("--jobs,-j", jobs, "episodes in parallel (each NMPC needs about one core)")
      ->check(CLI::Range(1, 64));
  app.add_option("--out", out_dir, "campaign folder: episodes.jsonl, summary.json, runs/, plots");
  app.add_option("--duration", duration, "simulated seconds per episode")->check(CLI::PositiveNumber);
  app.add_option("--success-distance", success_distance, "metres along +x to reach without a fall")
      ->check(CLI::PositiveNumber);
  app.add_option("--shard", shard_text,
                 "I/N: run only the I-th (0-based) of N round-robin slices of the seeds");
  app.add_option("--config", config_path, "deployment (default: config/sim.yaml)");
  app.add_option("--world", world,
                 "ideal | realistic | FILE: the world of every episode (default realistic)");
  app.add_option(
         "--clock", clock,
         "lockstep (deterministic, parallel) | wall (real time, as on the robot: one episode at a time, "
         "on a quiet machine)")
      ->check(CLI::IsMember({"lockstep", "wall"}));
  app.add_option("--pin", pin,
                 "auto: on the wall clock the NMPC gets the last CPU to itself and the rest of the stack the "
                 "others (the deployment's nmpc_cpus / stack_cpus variables), as on the robot; off: no affinity")
      ->check(CLI::IsMember({"auto", "off"}));
  app.add_option(
      "--preset", preset_name,
      "NAME|FILE: a named condition (config/presets/: paper): deployment variables and world keys, "
      "as defaults under --var and --world-set");
  app.add_option(
      "--world-set", world_set,
      "KEY.PATH=VALUE: change one key of every episode's world (compute.mode=none, "
      "actuators.arm.armature=[4,4,4,1]); the campaign's world is then OUT/world.yaml, named after "
      "every change; repeatable");
  app.add_option("--var", extra_vars,
                 "NAME=VALUE: a deployment variable for every episode (e.g. nmpc_iterations=60); each run's "
                 "command.txt records it");
  std::string kill_text;
  app.add_option(
      "--kill", kill_text,
      "PROCESS@T or PROCESS@T0:T1: each episode SIGKILLs PROCESS at T, or at a per-seed time spread over "
      "[T0, T1) (the fault campaign of an NMPC loss: --kill nmpc@6:20)");
  app.add_option("--scenario", scenario_path, "scenario (default: <config dir>/scenarios/trot_blocks.yaml)");
  app.add_option("--teleop", teleop_path,
                 "reference script (default: the deployment's, teleop/trot_forward.yaml)");
  app.add_option("--dds-domain-base", domain_base,
                 "each episode takes the first free DDS domain from BASE on (lock files in --lock-dir)")
      ->check(CLI::Range(0, kMaxDdsDomain));
  app.add_option("--lock-dir", lock_dir,
                 "where the DDS domain locks live (default /run/lock, else /tmp): host-wide");
  app.add_option("--stack-prefix", stack_prefix, "stack names PREFIX<seed> (default: tb<pid>s)");
  app.add_option("--episode-timeout", episode_timeout,
                 "wall seconds before an episode is killed (default 60 x duration + 300)");
  app.add_option("--locomanip", locomanip_path,
                 "the locomanip front command (default: the sibling of this program)");
  app.add_flag("--json", json, "print the summary JSON on stdout (progress stays on stderr)");
  app.add_flag("--no-plot", no_plot, "do not draw the plots");
  app.add_flag("--dry-run", dry_run, "list the episodes that would run and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  if (controller != "decomposition" && controller != "kinocentroidal" && controller != "both") {
    std::fprintf(stderr, "%s: --controller %s: expected decomposition, kinocentroidal or both\n", kProg,
                 controller.c_str());
    return 2;
  }
  const std::vector<std::string> controllers =
      controller == "both" ? std::vector<std::string>{"decomposition", "kinocentroidal"}
                           : std::vector<std::string>{controller};

  std::vector<int64_t> seeds;
  Shard shard;
  try {
    seeds = ParseSeeds(seeds_text);
    shard = ParseShard(shard_text);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s: %s\n", kProg, e.what());
    return 2;
  }
  const std::vector<int64_t> selected = ShardSeeds(seeds, shard);
  if (config_path.empty()) config_path = FindDefaultConfig();
  if (!fs::exists(config_path)) {
    std::fprintf(stderr, "%s: deployment %s does not exist\n", kProg, config_path.c_str());
    return 2;
  }
  config_path = fs::canonical(config_path).string();
  if (scenario_path.empty())
    scenario_path = (fs::path(config_path).parent_path() / "scenarios/trot_blocks.yaml").string();
  if (!fs::exists(scenario_path)) {
    std::fprintf(stderr, "%s: scenario %s does not exist\n", kProg, scenario_path.c_str());
    return 2;
  }
  scenario_path = fs::canonical(scenario_path).string();
  if (!teleop_path.empty()) {
    if (!fs::exists(teleop_path)) {
      std::fprintf(stderr, "%s: teleop script %s does not exist\n", kProg, teleop_path.c_str());
      return 2;
    }
    teleop_path = fs::canonical(teleop_path).string();
  }
  bool has_domain_var = false, has_pin_vars = false;
  std::optional<tools::KillSpec> kill;
  tools::Preset preset;
  try {
    const auto probe = daemon::LoadDeploymentConfig(config_path);
    if (!preset_name.empty()) {
      // The preset's variables go under the explicit ones (which win), and through the same checks.
      preset = tools::LoadPreset(preset_name, config_path);
      tools::ApplyPresetDefaults(preset, &extra_vars, &world_set);
    }
    has_domain_var = probe.variables.count("dds_domain") != 0;
    has_pin_vars = probe.variables.count("nmpc_cpus") != 0 && probe.variables.count("stack_cpus") != 0;
    // The variables this program sets itself stay its own: an override would make the campaign lie about them.
    static const std::set<std::string> kOwn = {
        "seed",       "out_dir",  "dds_domain",           "teleop",          "controller",
        "nmpc",       "gait",     "arm_pd_config",        "world",           "nmpc_cpus",
        "stack_cpus", "scenario", "initial_perturbation", "command_offset_s"};
    for (const std::string& v : extra_vars) {
      const auto eq = v.find('=');
      const std::string name = v.substr(0, eq);
      if (eq == std::string::npos || name.empty()) {
        std::fprintf(stderr, "%s: --var %s: expected NAME=VALUE\n", kProg, v.c_str());
        return 2;
      }
      if (probe.variables.count(name) == 0 || kOwn.count(name) != 0) {
        std::fprintf(stderr, "%s: --var %s: %s\n", kProg, v.c_str(),
                     kOwn.count(name) ? "set by bench terrain itself (use its own option)"
                                      : ("the deployment " + config_path + " declares no such variable").c_str());
        return 2;
      }
    }
    if (!kill_text.empty()) kill = tools::ParseKillSpec(kill_text);
    if (repeats > 1 && (probe.variables.count("initial_perturbation") == 0 ||
                        probe.variables.count("command_offset_s") == 0)) {
      std::fprintf(stderr,
                   "%s: --repeats %d: the deployment %s has no variables 'initial_perturbation' and "
                   "'command_offset_s' (config/sim.yaml declares them)\n",
                   kProg, repeats, config_path.c_str());
      return 2;
    }
    if (!teleop_path.empty() && probe.variables.count("teleop") == 0) {
      std::fprintf(stderr, "%s: --teleop: the deployment %s has no variable 'teleop'\n", kProg,
                   config_path.c_str());
      return 2;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", kProg, e.what());
    return 2;
  }
  if (clock == "wall" && jobs > 1) {
    // Parallel wall-clock episodes share the cores and change each other's timing: that is not the robot.
    std::fprintf(stderr, "%s: --clock wall runs one episode at a time (--jobs %d ignored)\n", kProg, jobs);
    jobs = 1;
  }
  // Wall clock, one episode at a time: the NMPC alone on the last CPU, everything else (the simulator included)
  // on the others. Unpinned, the simulator shared the NMPC's core in some runs and the baseline lost Ipopt
  // iterations to it (tools/bench/README.md, "The baseline on the wall clock after the fixes").
  std::vector<std::string> pin_args;
  const unsigned cpus = std::thread::hardware_concurrency();
  if (clock == "wall" && pin == "auto" && has_pin_vars && cpus >= 2) {
    std::string stack_cpus;
    for (unsigned c = 0; c + 1 < cpus; ++c) stack_cpus += (c ? "," : "") + std::to_string(c);
    pin_args = {"--var", "nmpc_cpus=" + std::to_string(cpus - 1), "--var", "stack_cpus=" + stack_cpus};
    std::fprintf(stderr, "%s: wall clock: the NMPC pinned to CPU %u, the rest of the stack to CPU %s (--pin off: none)\n",
                 kProg, cpus - 1, stack_cpus.c_str());
  } else if (clock == "wall" && pin == "auto") {
    std::fprintf(stderr, "%s: wall clock unpinned: %s\n", kProg,
                 cpus < 2 ? "one CPU" : "the deployment declares no nmpc_cpus / stack_cpus variables");
  }
  if (!has_domain_var && jobs > 1) {
    std::fprintf(stderr,
                 "%s: --jobs %d needs one DDS domain per episode, but the deployment %s has no variable "
                 "'dds_domain' (config/sim.yaml declares it)\n",
                 kProg, jobs, config_path.c_str());
    return 2;
  }
  if (locomanip_path.empty()) locomanip_path = SelfDirectory() + "/locomanip";
  if (::access(locomanip_path.c_str(), X_OK) != 0) {
    std::fprintf(stderr, "%s: %s is missing (build the locomanip target)\n", kProg, locomanip_path.c_str());
    return 2;
  }
  if (stack_prefix.empty()) stack_prefix = "tb" + std::to_string(::getpid()) + "s";
  if (episode_timeout <= 0) episode_timeout = 60 * duration + 300;

  CampaignSpec spec;
  spec.scenario = ScenarioName(scenario_path);
  spec.duration_s = duration;
  spec.success_distance_m = success_distance;
  spec.clock = clock;
  if (kill) spec.killed_process = kill->process;
  // The world: a preset name, or a file whose `name` the episodes carry. Campaigns default to the realistic
  // one.
  std::string world_file;
  try {
    config::WorldSpec world_spec;
    world_file = locomanip::tools::ResolveWorld(world, config_path, &world_spec);
    spec.world = world_spec.name;
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "%s: --world %s: %s\n", kProg, world.c_str(), e.what());
    return 2;
  }

  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) {
    std::fprintf(stderr, "%s: cannot create %s: %s\n", kProg, out_dir.c_str(), ec.message().c_str());
    return 2;
  }
  const std::string out_abs = fs::canonical(out_dir).string();
  if (!world_set.empty()) {
    // Every episode runs in the derived world; its name (realistic+compute.mode=none) is the campaign's
    // world, so a folder of one variation refuses the episodes of another.
    try {
      config::WorldSpec derived;
      world_file = tools::DeriveWorld(world_file, world_set, out_abs + "/world.yaml", &derived);
      spec.world = derived.name;
    } catch (const config::ConfigError& e) {
      std::fprintf(stderr, "%s: --world-set: %s\n", kProg, e.what());
      return 2;
    }
  }
  const std::string episodes_path = out_abs + "/episodes.jsonl", errors_path = out_abs + "/errors.jsonl";

  // Resume: what this folder already holds.
  std::vector<std::string> warnings;
  std::vector<Episode> existing = ReadEpisodes(episodes_path, &warnings);
  for (const auto& w : warnings) std::fprintf(stderr, "%s: warning: %s\n", kProg, w.c_str());
  std::set<std::tuple<std::string, int64_t, int>> done;
  for (const auto& e : existing) {
    if (e.perturbation != ExpectedPerturbation(e.seed, e.repeat, repeats)) {
      std::fprintf(stderr,
                   "%s: %s holds %s seed %lld repeat %d with perturbation '%s', this campaign (--repeats %d) "
                   "gives it '%s': use another --out, or the same --repeats to resume\n",
                   kProg, episodes_path.c_str(), e.controller.c_str(), static_cast<long long>(e.seed),
                   e.repeat, e.perturbation.c_str(), repeats,
                   ExpectedPerturbation(e.seed, e.repeat, repeats).c_str());
      return 2;
    }
    if (e.scenario != spec.scenario || e.world != spec.world || e.clock != spec.clock ||
        std::fabs(e.duration_s - spec.duration_s) > 1e-9 ||
        std::fabs(e.success_distance_m - spec.success_distance_m) > 1e-9) {
      std::fprintf(stderr,
                   "%s: %s holds episodes of another campaign (seed %lld: scenario %s, world %s, %s clock, "
                   "%.3g s, goal "
                   "%.3g m; this one: %s, world %s, %s clock, %.3g s, %.3g m): use another --out, or the "
                   "same parameters "
                   "to resume\n",
                   kProg, episodes_path.c_str(), static_cast<long long>(e.seed), e.scenario.c_str(),
                   e.world.c_str(), e.clock.c_str(), e.duration_s, e.success_distance_m,
                   spec.scenario.c_str(), spec.world.c_str(), spec.clock.c_str(), spec.duration_s,
                   spec.success_distance_m);
      return 2;
    }
    done.insert({e.controller, e.seed, e.repeat});
  }
  // Repeat-major: the first repeat of every seed before the second of any, so a cut-short campaign is
  // balanced.
  std::vector<std::tuple<std::string, int64_t, int>> todo;
  for (int r = 0; r < repeats; ++r)
    for (const auto& c : controllers)
      for (int64_t s : selected)
        if (!done.count({c, s, r})) todo.push_back({c, s, r});
  const std::size_t total = todo.size();
  std::fprintf(
      stderr,
      "%s: %s, seeds %s%s%s: %zu episodes, %zu already in %s, %zu to run, %d in parallel, %.1f s each "
      "(%s)\n",
      kProg, spec.scenario.c_str(), FormatSeeds(selected).c_str(),
      shard.count > 1 ? (" (shard " + shard_text + " of " + FormatSeeds(seeds) + ")").c_str() : "",
      repeats > 1 ? (" x " + std::to_string(repeats) + " perturbed repeats").c_str() : "",
      selected.size() * controllers.size() * repeats, selected.size() * controllers.size() * repeats - total,
      episodes_path.c_str(), total, jobs, duration, config_path.c_str());
  if (dry_run) {
    for (const auto& [c, s, r] : todo)
      std::printf("%s %lld%s\n", c.c_str(), static_cast<long long>(s),
                  RepeatSuffix(r, ExpectedPerturbation(s, r, repeats)).c_str());
    return 0;
  }

  runtime::InstallStopSignalHandlers();
  ProgressPrinter progress;
  const double t0 = NowS();
  std::vector<Job> running;
  std::size_t next = 0, finished = 0, ok = 0, failed = 0, errors = 0;
  bool interrupted = false, forwarded = false, domain_wait_reported = false;
  auto print_status = [&](bool force) {
    progress.Status(
        CampaignStatusLine({finished, total, ok, failed, errors, running.size(), false, "ok", "failed"},
                           NowS() - t0),
        force);
  };
  auto print_event = [&](const std::string& text) { progress.Event(text); };

  while (true) {
    if (runtime::StopRequested().load()) interrupted = true;
    if (interrupted && !forwarded) {
      forwarded = true;
      print_event(std::string(kProg) +
                  ": interrupted: stopping the running episodes (they are not recorded; a "
                  "second invocation resumes)");
      for (auto& j : running) j.child.Terminate();
    }
    // Launch into free slots.
    while (!interrupted && running.size() < static_cast<std::size_t>(jobs) && next < todo.size()) {
      Job j;
      int domain = -1, domain_fd = -1;
      if (has_domain_var) {
        domain = AcquireDomain(domain_base, kMaxDdsDomain + 1, lock_dir, &domain_fd);
        if (domain < 0) {
          if (!domain_wait_reported)
            print_event(std::string(kProg) + ": no free DDS domain in [" + std::to_string(domain_base) +
                        ", " + std::to_string(kMaxDdsDomain) + "] (locks " + lock_dir +
                        "/locomanip-dds-domain-*.lock held by other episodes); waiting");
          domain_wait_reported = true;
          break;
        }
      }
      std::tie(j.controller, j.seed, j.repeat) = todo[next];
      j.perturbation = ExpectedPerturbation(j.seed, j.repeat, repeats);
      ++next;
      char name[40];
      if (j.perturbation.empty())
        std::snprintf(name, sizeof(name), "seed_%06lld", static_cast<long long>(j.seed));
      else
        std::snprintf(name, sizeof(name), "seed_%06lld_r%d", static_cast<long long>(j.seed), j.repeat);
      j.run_dir_rel = "runs/" + j.controller + "/" + name;
      const std::string run_dir_abs = out_abs + "/" + j.run_dir_rel;
      ResetDirectory(run_dir_abs);
      const std::string stack = stack_prefix + std::to_string(j.seed) +
                                (controllers.size() > 1 ? j.controller.substr(0, 1) : "") +
                                (j.perturbation.empty() ? "" : "r" + std::to_string(j.repeat));
      std::vector<std::string> args{locomanip_path,   "run",
                                    "--config",       config_path,
                                    "--scenario",     scenario_path,
                                    "--seed",         std::to_string(j.seed),
                                    "--out",          run_dir_abs,
                                    "--stack",        stack,
                                    "--summary-json", run_dir_abs + "/run_summary.json"};
      std::ostringstream d;
      d.precision(12);
      d << duration;
      args.insert(args.end(), {"--duration", d.str()});
      for (const auto& a : ControllerRunArgs(j.controller)) args.push_back(a);
      args.insert(args.end(), {"--world", world_file, "--clock", clock});
      if (has_domain_var) args.insert(args.end(), {"--var", "dds_domain=" + std::to_string(domain)});
      if (!teleop_path.empty()) args.insert(args.end(), {"--var", "teleop=" + teleop_path});
      args.insert(args.end(), pin_args.begin(), pin_args.end());
      for (const std::string& v : extra_vars) args.insert(args.end(), {"--var", v});
      if (!j.perturbation.empty()) {
        const Perturbation p = DrawPerturbation(j.seed, j.repeat);
        args.insert(args.end(), {"--var", "initial_perturbation=" + p.InitialPoseArgument(), "--var",
                                 "command_offset_s=" + p.CommandOffsetArgument()});
      }
      if (kill) {
        std::ostringstream k;
        k.precision(12);
        k << kill->process << "@" << tools::KillTime(*kill, j.seed);
        args.insert(args.end(), {"--kill", k.str()});
      }
      if (!j.child.Start(args, run_dir_abs, stack, domain, domain_fd)) {
        print_event(std::string(kProg) + ": fork failed: " + std::strerror(errno));
        interrupted = true;
        break;
      }
      running.push_back(std::move(j));
    }
    if (running.empty() && (next >= todo.size() || interrupted)) break;

    // Reap finished episodes; enforce the wall limit.
    for (std::size_t i = 0; i < running.size();) {
      Job& j = running[i];
      int rc = -1;
      if (!j.child.Poll(episode_timeout, &rc)) {
        ++i;
        continue;
      }
      const double wall = j.child.wall_s();
      const std::string& run_dir_abs = j.child.run_dir_abs();
      ++finished;
      std::string error;
      std::optional<Episode> e;
      if (interrupted) {
        error = "interrupted";
      } else if (j.child.timed_out()) {
        error = "killed after the episode timeout of " + Duration(episode_timeout) + " (wall)";
      } else {
        std::string perr;
        const auto sim = ParseFlatJson(ReadFile(run_dir_abs + "/sim_summary.json"), &perr);
        const auto run = ParseFlatJson(ReadFile(run_dir_abs + "/run_summary.json"), &perr, /*lenient=*/true);
        std::string serr;
        const auto series = ReadSeries(run_dir_abs + "/series.csv", &serr);
        if (!sim) {
          error = "no simulator summary (locomanip run exited " + std::to_string(rc) + "; see " +
                  run_dir_abs + "/run.log and stack.log)";
        } else {
          e = ClassifyEpisode(j.seed, j.controller, spec, *sim, run ? *run : FlatJson{},
                              series ? &*series : nullptr, &error);
          if (e && !std::isfinite(e->wall_time_s)) e->wall_time_s = wall;
        }
      }
      char head[96];
      std::snprintf(head, sizeof(head), "%s seed %lld%s", j.controller.c_str(),
                    static_cast<long long>(j.seed), RepeatSuffix(j.repeat, j.perturbation).c_str());
      if (e) {
        e->run_dir = j.run_dir_rel;
        e->repeat = j.repeat;
        e->perturbation = j.perturbation;
        if (!AppendLine(episodes_path, EpisodeToJson(*e))) {
          print_event(std::string(kProg) + ": cannot append to " + episodes_path);
          interrupted = true;
        }
        if (e->success)
          ++ok;
        else
          ++failed;
        char line[512];
        std::snprintf(
            line, sizeof(line), "%s: %s, %.2f m, max |roll| %.2f |pitch| %.2f rad, solve p50 %.1f ms (%s)",
            head, e->success ? "success" : ("FAILED: " + e->failure_reason).c_str(), e->distance_m,
            e->max_abs_roll_rad, e->max_abs_pitch_rad, e->nmpc_solve_ms_p50, Duration(wall).c_str());
        print_event(line);
      } else {
        ++errors;
        if (error != "interrupted") {
          tools::JsonWriter w;
          w.BeginObject();
          w.Field("seed", j.seed);
          w.Field("repeat", static_cast<int64_t>(j.repeat));
          w.Field("controller", j.controller);
          w.Field("error", error);
          w.Field("exit_code", rc);
          w.Field("run_dir", j.run_dir_rel);
          w.Field("wall_time_s", wall);
          w.EndObject();
          AppendLine(errors_path, w.str());
        }
        print_event(std::string(head) + ": ERROR (not a result, run again on resume): " + error);
      }
      running.erase(running.begin() + static_cast<std::ptrdiff_t>(i));
      print_status(true);
    }
    print_status(false);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  progress.Finish();

  // The summary covers every episode of the folder (earlier invocations included).
  warnings.clear();
  const std::vector<Episode> all = ReadEpisodes(episodes_path, &warnings);
  std::set<std::tuple<std::string, int64_t, int>> have;
  for (const auto& e : all) have.insert({e.controller, e.seed, e.repeat});
  std::vector<int64_t> missing;
  for (int r = 0; r < repeats; ++r)
    for (const auto& c : controllers)
      for (int64_t s : selected)
        if (!have.count({c, s, r})) missing.push_back(s);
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
  const std::string summary = SummaryJson(spec, all,
                                          {{"requested_seeds", quoted(FormatSeeds(selected))},
                                           {"shard", quoted(shard_text)},
                                           {"repeats", std::to_string(repeats)},
                                           {"preset", quoted(preset.name)},
                                           {"variables", quoted_list(extra_vars)},
                                           {"world_set", quoted_list(world_set)},
                                           {"missing_seeds", quoted(FormatSeeds(missing))},
                                           {"config", quoted(config_path)},
                                           {"git_revision", quoted(kGitRevision)},
                                           {"scenario_file", quoted(scenario_path)}});
  if (!WriteFileAtomic(out_abs + "/summary.json", summary + "\n")) {
    std::fprintf(stderr, "%s: cannot write %s/summary.json\n", kProg, out_abs.c_str());
    return 2;
  }
  const std::vector<std::string> pngs = no_plot || all.empty() ? std::vector<std::string>{} : Plot(out_abs);
  if (json)
    std::printf("%s\n", summary.c_str());
  else
    PrintHuman(spec, all, out_abs, pngs);
  if (interrupted) return 130;
  if (!missing.empty()) {
    std::fprintf(stderr,
                 "%s: %zu requested episodes have no result (errors: %s); run the same command again\n",
                 kProg, missing.size(), errors_path.c_str());
    return 1;
  }
  return 0;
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
  return RunMain(argc, argv);
}
