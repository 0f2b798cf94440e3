// `locomanip bench terrain` end to end on the real stack (config/sim.yaml, lockstep clock): a 2-seed campaign
// of 6-second episodes (stand-up and the first steps, so every episode is a "short" failure). Claims:
//   - episodes.jsonl has one line per episode with the documented keys, the failure reason names what
//   happened and
//     where; summary.json has {"controllers": [{"name", "episodes", "success_rate", ...}]}; --json prints it;
//   - a second invocation with the same arguments runs nothing new and leaves the results as they were
//   (resume);
//   - two shards (--shard 0/2, 1/2) run at the same time with the same options (the DDS domain locks keep
//   them
//     apart) and `merge` give the same campaign: the same seeds, the same distance_m to the last digit and
//     the same final state hash as the single run (determinism on the lockstep clock);
//   - --controller kinocentroidal / both select the baseline's episodes (both: every seed for each
//   controller).
// Behaviour only, never timing.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "read_file.hpp"
#include "shell_command.hpp"
#include "tools/bench/episode_statistics.hpp"
#include "tools/bench/terrain_bench.hpp"

namespace locomanip::tools::bench {
namespace {

using ::locomanip::test::ReadFile;

namespace fs = std::filesystem;

std::string Env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}
std::string BinDir() {
  return Env("LOCOMANIP_BIN_DIR");
}

using ::locomanip::test::CommandResult;
using ::locomanip::test::RunShell;


std::vector<std::string> Lines(const std::string& path) {
  std::vector<std::string> out;
  std::ifstream in(path);
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) out.push_back(l);
  return out;
}

class TempDir {
 public:
  explicit TempDir(const std::string& tag)
      : path_(Env("LOCOMANIP_TEST_DIR") + "/" + tag + "." + std::to_string(::getpid())) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    if (!::testing::Test::HasFailure()) fs::remove_all(path_);  // kept for inspection when a claim failed
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// The bench, run again (it resumes) while it exits 1: some of the supervisor's checks are on the wall clock
// and an overloaded machine can make an episode an error (never a result); the next invocation runs it again.
CommandResult BenchUntilComplete(const std::string& cmd) {
  CommandResult r;
  for (int attempt = 0; attempt < 4; ++attempt) {
    r = RunShell(cmd);
    if (r.exit_code != 1) break;
  }
  return r;
}

std::string Bench() {
  return BinDir() + "/locomanip-bench-terrain --config " + Env("LOCOMANIP_SOURCE_DIR") + "/config/sim.yaml";
}

std::map<int64_t, Episode> BySeed(const std::string& dir) {
  std::vector<std::string> warnings;
  std::map<int64_t, Episode> out;
  for (const auto& e : ReadEpisodes(dir + "/episodes.jsonl", &warnings)) out[e.seed] = e;
  EXPECT_TRUE(warnings.empty()) << warnings.front();
  return out;
}

TEST(TerrainBench, ControllerSelectionAndBadArguments) {
  TempDir dir("tbench_kc");
  const auto kc =
      RunShell(Bench() + " --controller kinocentroidal --seeds 0:2 --dry-run --out " + dir.path() + "/out");
  EXPECT_EQ(kc.exit_code, 0) << kc.output;
  EXPECT_NE(kc.output.find("kinocentroidal 0\nkinocentroidal 1\n"), std::string::npos) << kc.output;
  EXPECT_EQ(kc.output.find("decomposition 0"), std::string::npos) << kc.output;
  const auto both =
      RunShell(Bench() + " --controller both --seeds 0:2 --dry-run --out " + dir.path() + "/out");
  EXPECT_EQ(both.exit_code, 0) << both.output;
  for (const char* line :
       {"decomposition 0\n", "decomposition 1\n", "kinocentroidal 0\n", "kinocentroidal 1\n"})
    EXPECT_NE(both.output.find(line), std::string::npos) << line << " in " << both.output;
  EXPECT_FALSE(fs::exists(dir.path() + "/out/episodes.jsonl"));
  const auto bad = RunShell(Bench() + " --controller mpc --out " + dir.path() + "/out");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  const auto seeds = RunShell(Bench() + " --seeds 5:2 --out " + dir.path() + "/out");
  EXPECT_EQ(seeds.exit_code, 2) << seeds.output;
  EXPECT_NE(seeds.output.find("seeds '5:2'"), std::string::npos) << seeds.output;
  const auto shard = RunShell(Bench() + " --shard 2/2 --out " + dir.path() + "/out");
  EXPECT_EQ(shard.exit_code, 2) << shard.output;
  // --var: a declared variable passes; one the bench sets itself, an undeclared one or no '=' is refused.
  EXPECT_EQ(RunShell(Bench() + " --seeds 0:1 --var nmpc_iterations=30 --dry-run --out " + dir.path() + "/out").exit_code, 0);
  for (const auto& [var, says] : std::vector<std::pair<std::string, std::string>>{
           {"seed=3", "set by bench terrain itself"},
           {"nope=3", "declares no such variable"},
           {"nope", "expected NAME=VALUE"}}) {
    const auto r = RunShell(Bench() + " --seeds 0:1 --var " + var + " --dry-run --out " + dir.path() + "/out");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(says), std::string::npos) << r.output;
  }
  // --repeats K: repeat-major order (every seed's first run before any second one).
  const auto rep = RunShell(Bench() + " --seeds 0:2 --repeats 2 --dry-run --out " + dir.path() + "/out");
  EXPECT_EQ(rep.exit_code, 0) << rep.output;
  EXPECT_NE(rep.output.find("decomposition 0 repeat 0\ndecomposition 1 repeat 0\ndecomposition 0 repeat 1\n"
                            "decomposition 1 repeat 1\n"),
            std::string::npos)
      << rep.output;
  EXPECT_NE(rep.output.find("x 2 perturbed repeats: 4 episodes"), std::string::npos) << rep.output;
  const auto rep_var =
      RunShell(Bench() + " --seeds 0:1 --var command_offset_s=0.1 --dry-run --out " + dir.path() + "/out");
  EXPECT_EQ(rep_var.exit_code, 2) << rep_var.output;
  // On the wall clock the NMPC is pinned by default (the machine has two CPUs or more) and --pin off says so.
  const auto wall = RunShell(Bench() + " --seeds 0:1 --clock wall --dry-run --out " + dir.path() + "/out");
  EXPECT_EQ(wall.exit_code, 0) << wall.output;
  if (std::thread::hardware_concurrency() >= 2) {
    EXPECT_NE(wall.output.find("the NMPC pinned to CPU"), std::string::npos) << wall.output;
  }
  const auto off = RunShell(Bench() + " --seeds 0:1 --clock wall --pin off --dry-run --out " + dir.path() + "/out");
  EXPECT_EQ(off.output.find("pinned"), std::string::npos) << off.output;
}

// Perturbed repeats on the real stack: one seed twice, each run from its own seeded start; the simulator
// reports the perturbation it applied, the teleop got its onset shift, and the two paths differ.
TEST(TerrainBench, PerturbedRepeatsRunOneSeedFromNearbyStarts) {
  TempDir dir("tbench_rep");
  const std::string out = dir.path() + "/rep";
  const auto run = BenchUntilComplete(Bench() +
                                      " --seeds 3 --repeats 2 --duration 4 --jobs 2 --dds-domain-base 150 "
                                      "--no-plot --out " +
                                      out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::vector<std::string> lines = Lines(out + "/episodes.jsonl");
  ASSERT_EQ(lines.size(), 2u);
  std::set<std::string> hashes;
  for (const auto& line : lines) {
    std::string error;
    const auto e = EpisodeFromJson(line, &error);
    ASSERT_TRUE(e) << error;
    const Perturbation p = DrawPerturbation(3, e->repeat);
    EXPECT_EQ(e->perturbation, p.Describe());
    EXPECT_NE(e->run_dir.find("seed_000003_r" + std::to_string(e->repeat)), std::string::npos) << e->run_dir;
    hashes.insert(e->final_state_hash);
    const auto sim = ParseJsonObject(ReadFile(out + "/" + e->run_dir + "/sim_summary.json"), &error);
    ASSERT_TRUE(sim) << error;
    record::Json pose;
    ASSERT_TRUE(record::ParseJson("[" + p.InitialPoseArgument() + "]", &pose, &error)) << error;
    EXPECT_EQ(sim->at("initial_perturbation"), pose);
    EXPECT_NE(ReadFile(out + "/" + e->run_dir + "/command.txt")
                  .find("command_offset_s=" + p.CommandOffsetArgument()),
              std::string::npos);
  }
  EXPECT_EQ(hashes.size(), 2u) << "two perturbed starts ended in the same state";
  std::string error;
  const auto top = ParseJsonObject(ReadFile(out + "/summary.json"), &error);
  ASSERT_TRUE(top) << error;
  EXPECT_EQ(Number(*top, "repeats"), 2);
  EXPECT_NE(record::DumpJson(top->at("controllers")).find("\"max_repeats\":2"), std::string::npos);
  // The same folder with another --repeats is another campaign: refused, nothing lost.
  const auto other = RunShell(Bench() + " --seeds 3 --duration 4 --no-plot --out " + out);
  EXPECT_EQ(other.exit_code, 2) << other.output;
  EXPECT_NE(other.output.find("the same --repeats to resume"), std::string::npos) << other.output;
  EXPECT_EQ(Lines(out + "/episodes.jsonl"), lines);
}

TEST(TerrainBench, SmokeCampaignResumeShardsMergeAndDeterminism) {
  TempDir dir("tbench");
  const std::string all = dir.path() + "/all", s0 = dir.path() + "/s0", s1 = dir.path() + "/s1",
                    merged = dir.path() + "/merged";
  const std::string common = " --seeds 0:2 --duration 6 ";

  // 1. The campaign: two episodes in parallel; --json prints the summary on stdout.
  const auto run =
      BenchUntilComplete(Bench() + common + "--jobs 2 --dds-domain-base 140 --out " + all + " --json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::vector<std::string> lines = Lines(all + "/episodes.jsonl");
  ASSERT_EQ(lines.size(), 2u) << ReadFile(all + "/episodes.jsonl");
  for (const auto& line : lines) {
    for (const char* key :
         {"\"seed\":", "\"controller\":\"decomposition\"", "\"success\":false",
          "\"distance_m\":", "\"reached_m\":", "\"failure\":", "\"failure_reason\":", "\"failure_x_m\":",
          "\"failure_t_s\":", "\"max_abs_roll_rad\":", "\"max_abs_pitch_rad\":", "\"nmpc_solve_ms_p50\":",
          "\"nmpc_solve_ms_p99\":", "\"nmpc_solve_ms_max\":", "\"wall_time_s\":", "\"final_state_hash\":",
          "\"run_dir\":\"runs/decomposition/seed_00000"})
      EXPECT_NE(line.find(key), std::string::npos) << key << " missing in " << line;
    std::string error;
    const auto e = EpisodeFromJson(line, &error);
    ASSERT_TRUE(e) << error;
    // 6 s: stand-up, then the first trot steps: short of the goal, and the reason says so, with where and
    // when.
    EXPECT_FALSE(e->failure.empty());
    EXPECT_FALSE(e->failure_reason.empty());
    if (e->failure == "short") {
      EXPECT_NE(e->failure_reason.find(" m of 10.0 m in 6.0 s"), std::string::npos) << e->failure_reason;
    }
    EXPECT_TRUE(std::isfinite(e->failure_x_m));
    EXPECT_TRUE(std::isfinite(e->failure_t_s));
    EXPECT_GT(e->nmpc_plans, 0);
    EXPECT_TRUE(fs::exists(all + "/" + e->run_dir + "/series.csv"));
  }
  std::string error;
  const std::string summary = ReadFile(all + "/summary.json");
  auto top = ParseJsonObject(summary, &error);
  ASSERT_TRUE(top) << error << summary;
  EXPECT_EQ(Text(*top, "bench"), "terrain");
  EXPECT_EQ(Text(*top, "scenario"), "trot_blocks");
  EXPECT_EQ(Number(*top, "episodes"), 2);
  EXPECT_EQ(Text(*top, "seeds"), "0:2");
  EXPECT_EQ(Text(*top, "missing_seeds"), "");
  const std::string controllers = record::DumpJson(top->at("controllers"));
  for (const char* key :
       {"\"name\":\"decomposition\"", "\"episodes\":2", "\"success_rate\":0", "\"success_rate_ci95\":",
        "\"failures\":{\"tilt\":", "\"nmpc_solve_ms_p50\":", "\"success_vs_distance\":[[0,1]"})
    EXPECT_NE(controllers.find(key), std::string::npos) << key << " missing in " << controllers;
  EXPECT_NE(run.output.find(summary.substr(0, summary.size() - 1)), std::string::npos)
      << "--json did not print summary.json:\n"
      << run.output;
  if (RunShell(BinDir() + "/locomanip-plot-terrain --check").exit_code == 0) {
    EXPECT_GT(fs::file_size(all + "/success_vs_distance.png"), 1000u);
    EXPECT_GT(fs::file_size(all + "/solve_time_hist.png"), 1000u);
  }

  // 2. Resume: the same command again runs nothing and changes nothing.
  const auto again = RunShell(Bench() + common + "--jobs 2 --dds-domain-base 140 --out " + all);
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("2 already in"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find(", 0 to run"), std::string::npos) << again.output;
  EXPECT_EQ(Lines(all + "/episodes.jsonl"), lines);
  // A different campaign in the same folder is refused.
  const auto other = RunShell(Bench() + " --seeds 0:2 --duration 7 --out " + all);
  EXPECT_EQ(other.exit_code, 2) << other.output;
  EXPECT_NE(other.output.find("another campaign"), std::string::npos) << other.output;

  // 3. Two shards at the same time with the same --dds-domain-base (the domain locks separate them), then
  // merge. Each shard in a shell loop that resumes it while it exits 1 (as BenchUntilComplete).
  auto shard = [&](const std::string& name, const std::string& spec, const std::string& out) {
    return "(for a in 1 2 3 4; do " + Bench() + common + "--shard " + spec +
           " --dds-domain-base 144 --no-plot --out " + out + " >> " + dir.path() + "/" + name +
           ".log 2>&1; rc=$?; [ $rc = 1 ] || break; done; echo " + name + "=$rc > " + dir.path() + "/" +
           name + ".rc)";
  };
  RunShell(shard("s0", "0/2", s0) + " & " + shard("s1", "1/2", s1) + " & wait");
  EXPECT_EQ(ReadFile(dir.path() + "/s0.rc"), "s0=0\n") << ReadFile(dir.path() + "/s0.log");
  EXPECT_EQ(ReadFile(dir.path() + "/s1.rc"), "s1=0\n") << ReadFile(dir.path() + "/s1.log");
  ASSERT_EQ(Lines(s0 + "/episodes.jsonl").size(), 1u);
  ASSERT_EQ(Lines(s1 + "/episodes.jsonl").size(), 1u);
  EXPECT_EQ(BySeed(s0).begin()->first, 0);
  EXPECT_EQ(BySeed(s1).begin()->first, 1);
  const auto merge = RunShell(BinDir() + "/locomanip bench terrain merge " + s0 + " " + s1 +
                              " --no-plot --json --out " + merged);
  ASSERT_EQ(merge.exit_code, 0) << merge.output;
  auto mtop = ParseJsonObject(ReadFile(merged + "/summary.json"), &error);
  ASSERT_TRUE(mtop) << error;
  EXPECT_EQ(Text(*mtop, "seeds"), "0:2");
  EXPECT_EQ(Number(*mtop, "episodes"), 2);
  EXPECT_NE(record::DumpJson(mtop->at("controllers")).find("\"episodes\":2"), std::string::npos);

  // 4. Determinism: every seed of the shards equals the single run's, to the last digit.
  const auto a = BySeed(all), m = BySeed(merged);
  ASSERT_EQ(m.size(), 2u);
  for (const auto& [seed, e] : a) {
    ASSERT_TRUE(m.count(seed)) << seed;
    EXPECT_EQ(m.at(seed).distance_text, e.distance_text) << "seed " << seed;
    EXPECT_FALSE(e.distance_text.empty());
    EXPECT_EQ(m.at(seed).final_state_hash, e.final_state_hash) << "seed " << seed;
    EXPECT_EQ(m.at(seed).failure_reason, e.failure_reason) << "seed " << seed;
    // The merged line points at the shard's run folder.
    EXPECT_TRUE(fs::exists(merged + "/" + m.at(seed).run_dir + "/series.csv")) << m.at(seed).run_dir;
  }
  // Merging the same results twice: duplicates are dropped silently when they agree.
  const auto dup = RunShell(BinDir() + "/locomanip-bench-terrain merge " + all + " " + s0 + " " + s1 +
                            " --no-plot --out " + merged + "2");
  ASSERT_EQ(dup.exit_code, 0) << dup.output;
  EXPECT_EQ(dup.output.find("warning"), std::string::npos) << dup.output;
  EXPECT_EQ(Lines(merged + "2/episodes.jsonl").size(), 2u);
}

}  // namespace
}  // namespace locomanip::tools::bench
