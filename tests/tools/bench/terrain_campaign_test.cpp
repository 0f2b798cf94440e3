// The run side of `locomanip bench terrain` without a stack (tools/bench/terrain_campaign.hpp): which
// episodes a folder still needs (repeat-major, resumable, another campaign's folder refused), the folder and
// stack names, the `locomanip run` command of an episode, and the job source's result and error lines
// through the shared job loop on a stand-in `locomanip` that writes a simulator summary.
#include "tools/bench/terrain_campaign.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

namespace locomanip::tools::bench {
namespace {

namespace fs = std::filesystem;

TerrainCampaign TwoSeedsTwoControllers() {
  TerrainCampaign c;
  c.spec.scenario = "trot_blocks";
  c.spec.world = "realistic";
  c.controllers = {"decomposition", "kinocentroidal"};
  c.seeds = {0, 1};
  c.out_abs = "/campaign";
  c.locomanip_path = "/bin/locomanip";
  c.config_path = "/config/sim.yaml";
  c.scenario_path = "/config/scenarios/trot_blocks.yaml";
  c.world_file = "/config/worlds/realistic.yaml";
  c.stack_prefix = "tb1s";
  return c;
}

Episode Done(const TerrainCampaign& c, const std::string& controller, int64_t seed, int repeat) {
  Episode e;
  e.controller = controller;
  e.seed = seed;
  e.repeat = repeat;
  e.perturbation = ExpectedPerturbation(seed, repeat, c.repeats);
  e.scenario = c.spec.scenario;
  e.world = c.spec.world;
  e.clock = c.spec.clock;
  e.duration_s = c.spec.duration_s;
  e.success_distance_m = c.spec.success_distance_m;
  return e;
}

TEST(TerrainCampaign, AResumedFolderRunsOnlyWhatIsMissingRepeatMajor) {
  TerrainCampaign c = TwoSeedsTwoControllers();
  c.repeats = 2;
  std::string error;
  const auto todo =
      EpisodesToRun(c, {Done(c, "decomposition", 1, 0), Done(c, "kinocentroidal", 0, 1)}, &error);
  ASSERT_TRUE(todo) << error;
  EXPECT_EQ(*todo, (std::vector<EpisodeKey>{{"decomposition", 0, 0},
                                            {"kinocentroidal", 0, 0},
                                            {"kinocentroidal", 1, 0},
                                            {"decomposition", 0, 1},
                                            {"decomposition", 1, 1},
                                            {"kinocentroidal", 1, 1}}));
  EXPECT_EQ(MissingSeeds(c, {Done(c, "decomposition", 1, 0)}).size(), 7u);
  // A fresh campaign runs every controller of a seed before the next seed: stopped anywhere, it is paired.
  const auto fresh = EpisodesToRun(c, {}, &error);
  ASSERT_TRUE(fresh) << error;
  ASSERT_GE(fresh->size(), 4u);
  EXPECT_EQ(std::vector<EpisodeKey>(fresh->begin(), fresh->begin() + 4),
            (std::vector<EpisodeKey>{{"decomposition", 0, 0},
                                     {"kinocentroidal", 0, 0},
                                     {"decomposition", 1, 0},
                                     {"kinocentroidal", 1, 0}}));
}

TEST(TerrainCampaign, AFolderOfAnotherCampaignIsRefusedSayingHow) {
  TerrainCampaign c = TwoSeedsTwoControllers();
  std::string error;
  Episode other_world = Done(c, "decomposition", 0, 0);
  other_world.world = "ideal";
  EXPECT_FALSE(EpisodesToRun(c, {other_world}, &error));
  EXPECT_NE(error.find("/campaign/episodes.jsonl holds episodes of another campaign"), std::string::npos)
      << error;
  EXPECT_NE(error.find("world ideal"), std::string::npos) << error;
  // The first (perturbed) repeat of a campaign of two in a folder resumed without --repeats.
  TerrainCampaign repeated = c;
  repeated.repeats = 2;
  EXPECT_FALSE(EpisodesToRun(c, {Done(repeated, "decomposition", 0, 0)}, &error));
  EXPECT_NE(error.find("the same --repeats to resume"), std::string::npos) << error;
}

TEST(TerrainCampaign, NamesAndTheRunCommandOfAnEpisode) {
  TerrainCampaign c = TwoSeedsTwoControllers();
  c.variables = {"nmpc_iterations=30"};
  c.kill = tools::ParseKillSpec("nmpc@9.5");
  const EpisodeKey key{"kinocentroidal", 42, 0};
  EXPECT_EQ(EpisodeRunDir(key, ""), "runs/kinocentroidal/seed_000042");
  EXPECT_EQ(EpisodeRunDir({"decomposition", 42, 3}, "p"), "runs/decomposition/seed_000042_r3");
  EXPECT_EQ(EpisodeStack(c, key, ""), "tb1s42k");
  EXPECT_EQ(EpisodeStack(c, {"decomposition", 42, 3}, "p"), "tb1s42dr3");
  const auto args = EpisodeRunArgs(c, key, "/campaign/runs/x", "tb1s42k", 150);
  EXPECT_EQ(args, (std::vector<std::string>{"/bin/locomanip", "run",
                                            "--config",       "/config/sim.yaml",
                                            "--scenario",     "/config/scenarios/trot_blocks.yaml",
                                            "--seed",         "42",
                                            "--out",          "/campaign/runs/x",
                                            "--stack",        "tb1s42k",
                                            "--summary-json", "/campaign/runs/x/run_summary.json",
                                            "--duration",     "30",
                                            "--controller",   "kinocentroidal",
                                            "--world",        "/config/worlds/realistic.yaml",
                                            "--clock",        "lockstep",
                                            "--var",          "dds_domain=150",
                                            "--var",          "nmpc_iterations=30",
                                            "--kill",         "nmpc@9.5"}));
  // Without domain locks: no dds_domain variable.
  const auto unlocked = EpisodeRunArgs(c, key, "/campaign/runs/x", "tb1s42k", -1);
  EXPECT_EQ(std::count(unlocked.begin(), unlocked.end(), "dds_domain=150"), 0);
}

// The job source through the job loop, `locomanip run` played by a shell script that writes what the
// simulator would (a seed ≥ 1 writes nothing: an error, not a result).
TEST(TerrainCampaign, TheJobsAppendOneResultOrErrorLinePerEpisode) {
  const std::string dir =
      (fs::temp_directory_path() / ("terrain_campaign_" + std::to_string(::getpid()))).string();
  ResetDirectory(dir);
  const std::string fake = dir + "/locomanip";
  std::ofstream(fake)
      << "#!/bin/sh\n"
         "while [ \"$1\" != --out ]; do shift; done; out=$2\n"
         "case \"$out\" in *seed_000000) printf '{\"scenario\":\"trot_blocks\",\"distance_m\":11.5,"
         "\"sim_time_s\":30,\"fell\":false}' > \"$out/sim_summary.json\";; esac\n";
  fs::permissions(fake, fs::perms::owner_all);
  TerrainCampaign c = TwoSeedsTwoControllers();
  c.controllers = {"decomposition"};
  c.out_abs = dir;
  c.locomanip_path = fake;
  c.stack_prefix = "ctest_tc" + std::to_string(::getpid()) + "s";
  c.episode_timeout_s = 60;
  std::string error;
  TerrainJobs jobs(c, *EpisodesToRun(c, {}, &error), "test");
  JobLoopOptions loop;
  loop.lock_domains = false;
  loop.poll_s = 0.02;
  loop.stop_requested = [] { return false; };
  ProgressPrinter progress;
  const JobLoopResult r = RunJobs(jobs, loop, progress);
  EXPECT_EQ(r.good, 1u);
  EXPECT_EQ(r.errors, 1u);
  std::vector<std::string> warnings;
  const auto episodes = ReadEpisodes(c.episodes_path(), &warnings);
  ASSERT_EQ(episodes.size(), 1u);
  EXPECT_EQ(episodes[0].seed, 0);
  EXPECT_TRUE(episodes[0].success);
  EXPECT_EQ(episodes[0].run_dir, "runs/decomposition/seed_000000");
  std::ifstream errors(c.errors_path());
  std::string line;
  ASSERT_TRUE(std::getline(errors, line));
  EXPECT_EQ(
      line.rfind("{\"seed\":1,\"repeat\":0,\"controller\":\"decomposition\",\"error\":\"no simulator summary",
                 0),
      0u)
      << line;
  EXPECT_NE(line.find("\"exit_code\":0,\"run_dir\":\"runs/decomposition/seed_000001\",\"wall_time_s\":"),
            std::string::npos)
      << line;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace locomanip::tools::bench
