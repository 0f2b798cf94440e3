// The run side of `locomanip bench terrain`: the episodes a campaign folder still needs (resume from
// OUT/episodes.jsonl, refusing a folder of another campaign), the `locomanip run` command of one episode, and
// the JobSource that runs them through the shared job loop (campaign_jobs.hpp), appending one line per
// episode to OUT/episodes.jsonl (or OUT/errors.jsonl when a run is no result). terrain_bench_main.cpp parses
// the options into a TerrainCampaign; the pieces that need no process are in terrain_bench.hpp.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "tools/bench/campaign_jobs.hpp"
#include "tools/bench/terrain_bench.hpp"
#include "tools/common/scheduled_kill.hpp"
#include "tools/common/scheduled_stop.hpp"

namespace locomanip::tools::bench {

// One campaign as its options chose it, every path absolute.
struct TerrainCampaign {
  CampaignSpec spec;                     // what every episode line carries
  std::vector<std::string> controllers;  // decomposition, kinocentroidal (in this order with both)
  std::vector<int64_t> seeds;            // this shard's
  int repeats = 1;                       // runs per seed (> 1: perturbed)
  std::string out_abs;                   // the campaign folder
  std::string locomanip_path, config_path, scenario_path, world_file;
  std::string teleop_path;              // "" = the deployment's
  std::vector<std::string> variables;   // NAME=VALUE for every episode (the preset's included)
  std::vector<std::string> pin_args;    // --var nmpc_cpus=… --var stack_cpus=… on the wall clock
  std::optional<tools::KillSpec> kill;  // --kill
  std::optional<tools::StopSpec> stop;  // --stop
  std::string stack_prefix;             // stack names <prefix><seed>[c][rR]
  bool lock_domains = true;             // the deployment has a dds_domain variable
  int domain_base = 100;                // the first DDS domain an episode may take
  double episode_timeout_s = 0;         // wall limit per episode

  std::string episodes_path() const { return out_abs + "/episodes.jsonl"; }
  std::string errors_path() const { return out_abs + "/errors.jsonl"; }
};

// (controller, seed, repeat): one episode.
using EpisodeKey = std::tuple<std::string, int64_t, int>;

// The perturbation repeat `repeat` of `seed` has in a campaign of `repeats` per seed: none for a campaign of
// one (the seed's nominal start, every campaign before repeats existed), else the seeded draw.
std::string ExpectedPerturbation(int64_t seed, int repeat, int repeats);
// " repeat R" for a perturbed repeat (or any repeat but 0), "" for a campaign without repeats.
std::string RepeatSuffix(int repeat, const std::string& perturbation);

// The episodes of `campaign` that `existing` (the folder's episodes.jsonl) lacks, repeat-major (the first
// repeat of every seed before the second of any, so a cut-short campaign is balanced). nullopt with *error
// when the folder holds episodes of another campaign (scenario, world, clock, duration, goal, repeats).
std::optional<std::vector<EpisodeKey>> EpisodesToRun(const TerrainCampaign& campaign,
                                                     const std::vector<Episode>& existing,
                                                     std::string* error);

// The requested seeds of `campaign` (one per missing episode) that have no result in `episodes`.
std::vector<int64_t> MissingSeeds(const TerrainCampaign& campaign, const std::vector<Episode>& episodes);

// The folder of an episode relative to the campaign's (runs/<controller>/seed_000042[_r1]) and its stack.
std::string EpisodeRunDir(const EpisodeKey& key, const std::string& perturbation);
std::string EpisodeStack(const TerrainCampaign& campaign, const EpisodeKey& key,
                         const std::string& perturbation);
// The `locomanip run` command of one episode on DDS domain `domain` (-1: none).
std::vector<std::string> EpisodeRunArgs(const TerrainCampaign& campaign, const EpisodeKey& key,
                                        const std::string& run_dir_abs, const std::string& stack, int domain);

// The episodes `todo` of `campaign` as jobs: the result of each classified (ClassifyEpisode) and appended.
class TerrainJobs : public JobSource {
 public:
  TerrainJobs(const TerrainCampaign& campaign, std::vector<EpisodeKey> todo, std::string prog);
  std::optional<std::size_t> Peek() override;
  std::optional<JobLaunch> Prepare(std::size_t key, int domain, std::string* error) override;
  JobVerdict Finish(const FinishedJob& job) override;

 private:
  const TerrainCampaign& campaign_;
  std::vector<EpisodeKey> todo_;
  std::string prog_;
  std::size_t next_ = 0;
};

}  // namespace locomanip::tools::bench
