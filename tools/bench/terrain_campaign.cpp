#include "tools/bench/terrain_campaign.hpp"

#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "tools/bench/campaign_records.hpp"
#include "tools/bench/episode_statistics.hpp"

namespace locomanip::tools::bench {

namespace {

// A number with every digit the command line needs (12 significant).
std::string Exact(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

std::vector<std::string> ControllerRunArgs(const std::string& controller) {
  if (controller == "decomposition") return {"--controller", "decomposition"};
  if (controller == "kinocentroidal") return {"--controller", "kinocentroidal"};
  return {};
}

// Why an episode of the folder is not one of this campaign's ("" when it is).
std::string OtherCampaign(const TerrainCampaign& c, const Episode& e) {
  const std::string expected = ExpectedPerturbation(e.seed, e.repeat, c.repeats);
  char buf[2048];
  if (e.perturbation != expected) {
    std::snprintf(
        buf, sizeof(buf),
        "%s holds %s seed %lld repeat %d with perturbation '%s', this campaign (--repeats %d) gives "
        "it '%s': use another --out, or the same --repeats to resume",
        c.episodes_path().c_str(), e.controller.c_str(), static_cast<long long>(e.seed), e.repeat,
        e.perturbation.c_str(), c.repeats, expected.c_str());
    return buf;
  }
  const CampaignSpec& s = c.spec;
  if (e.scenario == s.scenario && e.world == s.world && e.clock == s.clock &&
      std::fabs(e.duration_s - s.duration_s) <= 1e-9 &&
      std::fabs(e.success_distance_m - s.success_distance_m) <= 1e-9)
    return "";
  std::snprintf(
      buf, sizeof(buf),
      "%s holds episodes of another campaign (seed %lld: scenario %s, world %s, %s clock, %.3g s, goal "
      "%.3g m; this one: %s, world %s, %s clock, %.3g s, %.3g m): use another --out, or the same "
      "parameters to resume",
      c.episodes_path().c_str(), static_cast<long long>(e.seed), e.scenario.c_str(), e.world.c_str(),
      e.clock.c_str(), e.duration_s, e.success_distance_m, s.scenario.c_str(), s.world.c_str(),
      s.clock.c_str(), s.duration_s, s.success_distance_m);
  return buf;
}

}  // namespace

std::string ExpectedPerturbation(int64_t seed, int repeat, int repeats) {
  return repeats > 1 || repeat > 0 ? DrawPerturbation(seed, repeat).Describe() : std::string();
}

std::string RepeatSuffix(int repeat, const std::string& perturbation) {
  return repeat == 0 && perturbation.empty() ? "" : " repeat " + std::to_string(repeat);
}

std::optional<std::vector<EpisodeKey>> EpisodesToRun(const TerrainCampaign& campaign,
                                                     const std::vector<Episode>& existing,
                                                     std::string* error) {
  std::set<EpisodeKey> done;
  for (const auto& e : existing) {
    if (const std::string why = OtherCampaign(campaign, e); !why.empty()) {
      *error = why;
      return std::nullopt;
    }
    done.insert({e.controller, e.seed, e.repeat});
  }
  // Seed by seed, every controller of a seed before the next seed: a campaign stopped anywhere (a time box, a
  // machine that goes away) leaves episodes paired on identical seeds, the comparison McNemar's test needs.
  std::vector<EpisodeKey> todo;
  for (int r = 0; r < campaign.repeats; ++r)
    for (int64_t s : campaign.seeds)
      for (const auto& c : campaign.controllers)
        if (!done.count({c, s, r})) todo.push_back({c, s, r});
  return todo;
}

std::vector<int64_t> MissingSeeds(const TerrainCampaign& campaign, const std::vector<Episode>& episodes) {
  std::set<EpisodeKey> have;
  for (const auto& e : episodes) have.insert({e.controller, e.seed, e.repeat});
  std::vector<int64_t> missing;
  for (int r = 0; r < campaign.repeats; ++r)
    for (const auto& c : campaign.controllers)
      for (int64_t s : campaign.seeds)
        if (!have.count({c, s, r})) missing.push_back(s);
  return missing;
}

std::string EpisodeRunDir(const EpisodeKey& key, const std::string& perturbation) {
  const auto& [controller, seed, repeat] = key;
  char name[40];
  if (perturbation.empty())
    std::snprintf(name, sizeof(name), "seed_%06lld", static_cast<long long>(seed));
  else
    std::snprintf(name, sizeof(name), "seed_%06lld_r%d", static_cast<long long>(seed), repeat);
  return "runs/" + controller + "/" + name;
}

std::string EpisodeStack(const TerrainCampaign& campaign, const EpisodeKey& key,
                         const std::string& perturbation) {
  const auto& [controller, seed, repeat] = key;
  return campaign.stack_prefix + std::to_string(seed) +
         (campaign.controllers.size() > 1 ? controller.substr(0, 1) : "") +
         (perturbation.empty() ? "" : "r" + std::to_string(repeat));
}

std::vector<std::string> EpisodeRunArgs(const TerrainCampaign& c, const EpisodeKey& key,
                                        const std::string& run_dir_abs, const std::string& stack,
                                        int domain) {
  const auto& [controller, seed, repeat] = key;
  std::vector<std::string> args{c.locomanip_path, "run",
                                "--config",       c.config_path,
                                "--scenario",     c.scenario_path,
                                "--seed",         std::to_string(seed),
                                "--out",          run_dir_abs,
                                "--stack",        stack,
                                "--summary-json", run_dir_abs + "/run_summary.json"};
  args.insert(args.end(), {"--duration", Exact(c.spec.duration_s)});
  for (const auto& a : ControllerRunArgs(controller)) args.push_back(a);
  args.insert(args.end(), {"--world", c.world_file, "--clock", c.spec.clock});
  if (domain >= 0) args.insert(args.end(), {"--var", "dds_domain=" + std::to_string(domain)});
  if (!c.teleop_path.empty()) args.insert(args.end(), {"--var", "teleop=" + c.teleop_path});
  args.insert(args.end(), c.pin_args.begin(), c.pin_args.end());
  for (const std::string& v : c.variables) args.insert(args.end(), {"--var", v});
  if (!ExpectedPerturbation(seed, repeat, c.repeats).empty()) {
    const Perturbation p = DrawPerturbation(seed, repeat);
    args.insert(args.end(), {"--var", "initial_perturbation=" + p.InitialPoseArgument(), "--var",
                             "command_offset_s=" + p.CommandOffsetArgument()});
  }
  if (c.kill)
    args.insert(args.end(), {"--kill", c.kill->process + "@" + Exact(tools::KillTime(*c.kill, seed))});
  if (c.stop)
    args.insert(args.end(),
                {"--stop", c.stop->when.process + "@" + Exact(tools::KillTime(c.stop->when, seed)) + "/" +
                               Exact(tools::StopDuration(*c.stop, seed))});
  return args;
}

TerrainJobs::TerrainJobs(const TerrainCampaign& campaign, std::vector<EpisodeKey> todo, std::string prog)
    : campaign_(campaign), todo_(std::move(todo)), prog_(std::move(prog)) {}

std::optional<std::size_t> TerrainJobs::Peek() {
  if (next_ >= todo_.size()) return std::nullopt;
  return next_;
}

std::optional<JobLaunch> TerrainJobs::Prepare(std::size_t key, int domain, std::string* /*error*/) {
  next_ = key + 1;
  const EpisodeKey& k = todo_[key];
  const std::string perturbation = ExpectedPerturbation(std::get<1>(k), std::get<2>(k), campaign_.repeats);
  JobLaunch launch;
  launch.run_dir_abs = campaign_.out_abs + "/" + EpisodeRunDir(k, perturbation);
  ResetDirectory(launch.run_dir_abs);
  launch.stack = EpisodeStack(campaign_, k, perturbation);
  launch.argv = EpisodeRunArgs(campaign_, k, launch.run_dir_abs, launch.stack, domain);
  launch.timeout_s = campaign_.episode_timeout_s;
  return launch;
}

JobVerdict TerrainJobs::Finish(const FinishedJob& job) {
  const auto& [controller, seed, repeat] = todo_[job.key];
  const std::string perturbation = ExpectedPerturbation(seed, repeat, campaign_.repeats);
  const std::string run_dir_rel = EpisodeRunDir(todo_[job.key], perturbation);
  std::string error = StoppedJobError(job, "episode");
  std::optional<Episode> e;
  if (error.empty()) {
    std::string perr, serr;
    const auto sim = ParseJsonObject(ReadFile(job.run_dir_abs + "/sim_summary.json"), &perr);
    const auto run =
        ParseJsonObject(ReadFile(job.run_dir_abs + "/run_summary.json"), &perr, /*lenient=*/true);
    const auto series = ReadSeries(job.run_dir_abs + "/series.csv", &serr);
    if (!sim) {
      error = "no simulator summary (locomanip run exited " + std::to_string(job.exit_code) + "; see " +
              job.run_dir_abs + "/run.log and stack.log)";
    } else {
      e = ClassifyEpisode(seed, controller, campaign_.spec, *sim, run ? *run : record::Json{},
                          series ? &*series : nullptr, &error);
      if (e && !std::isfinite(e->wall_time_s)) e->wall_time_s = job.wall_s;
    }
  }
  char head[96];
  std::snprintf(head, sizeof(head), "%s seed %lld%s", controller.c_str(), static_cast<long long>(seed),
                RepeatSuffix(repeat, perturbation).c_str());
  JobVerdict v;
  if (!e) {
    if (error != "interrupted")
      AppendLine(campaign_.errors_path(),
                 ErrorRecordJson(
                     // Init-captures, not the structured bindings themselves: clang 14 refuses to
                     // capture a structured binding (C++20 allows it; the fuzz build uses clang). seed
                     // and repeat are copied; controller is a reference to the todo_ entry's string (the
                     // lambda runs inside ErrorRecordJson, within this call).
                     [seed = seed, repeat = repeat, &controller = controller](JsonWriter& w) {
                       w.Field("seed", seed);
                       w.Field("repeat", static_cast<int64_t>(repeat));
                       w.Field("controller", controller);
                     },
                     error, job.exit_code, run_dir_rel, job.wall_s));
    v.event = std::string(head) + ": ERROR (not a result, run again on resume): " + error;
    return v;
  }
  e->run_dir = run_dir_rel;
  e->repeat = repeat;
  e->perturbation = perturbation;
  if (!AppendLine(campaign_.episodes_path(), EpisodeToJson(*e)))
    v.stop = prog_ + ": cannot append to " + campaign_.episodes_path();
  v.outcome = e->success ? JobOutcome::kGood : JobOutcome::kBad;
  char line[512];
  std::snprintf(
      line, sizeof(line), "%s: %s, %.2f m, max |roll| %.2f |pitch| %.2f rad, solve p50 %.1f ms (%s)", head,
      e->success ? "success" : ("FAILED: " + e->failure_reason).c_str(), e->distance_m, e->max_abs_roll_rad,
      e->max_abs_pitch_rad, e->nmpc_solve_ms_p50, Duration(job.wall_s).c_str());
  v.event = line;
  return v;
}

}  // namespace locomanip::tools::bench
