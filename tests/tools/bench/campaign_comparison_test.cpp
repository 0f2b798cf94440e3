// Two campaigns of the same episodes, paired per controller (tools/bench/campaign_comparison.hpp), and the
// command that prints it (`locomanip bench terrain compare A B`).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "shell_command.hpp"
#include "tools/bench/campaign_comparison.hpp"
#include "tools/bench/terrain_bench.hpp"

namespace locomanip::tools::bench {
namespace {

namespace fs = std::filesystem;

Episode Ep(const std::string& controller, int64_t seed, int repeat, bool success,
           const std::string& failure = "tilt") {
  Episode e;
  e.controller = controller;
  e.seed = seed;
  e.repeat = repeat;
  e.perturbation = "p" + std::to_string(seed) + "." + std::to_string(repeat);
  e.scenario = "trot_blocks";
  e.world = "realistic";
  e.duration_s = 30;
  e.success_distance_m = 10;
  e.success = success;
  e.distance_m = success ? 12 : 4;
  e.distance_text = success ? "12" : "4";
  e.reached_m = e.distance_m;
  e.failure = success ? "" : failure;
  e.failure_reason = success ? "" : failure + " at x = 4 m";
  return e;
}

TEST(CampaignComparison, PairsEachControllerOnSeedAndRepeatAndListsTheDiscordantEpisodes) {
  // Decomposition: B saves seed 2 r0 and seed 3 r1, loses seed 5 r2; seed 4 r0 fails in both.
  std::vector<Episode> a, b;
  for (int64_t seed = 0; seed < 6; ++seed)
    for (int r = 0; r < 3; ++r) {
      const bool a_ok = !(seed == 2 && r == 0) && !(seed == 3 && r == 1) && !(seed == 4 && r == 0);
      const bool b_ok = !(seed == 4 && r == 0) && !(seed == 5 && r == 2);
      a.push_back(Ep("decomposition", seed, r, a_ok));
      b.push_back(Ep("decomposition", seed, r, b_ok, "body_contact"));
      a.push_back(Ep("kinocentroidal", seed, r, true));
      b.push_back(Ep("kinocentroidal", seed, r, true));
    }
  std::string error;
  const auto c = CompareCampaigns(a, b, &error);
  ASSERT_EQ(c.size(), 2u) << error;
  const ControllerComparison& dec = c[0];
  EXPECT_EQ(dec.controller, "decomposition");
  EXPECT_EQ(dec.paired.pairs, 18);
  EXPECT_EQ(dec.paired.both_succeeded, 14);
  EXPECT_EQ(dec.paired.only_first, 1);   // only A succeeded: seed 5 r2
  EXPECT_EQ(dec.paired.only_second, 2);  // only B: seed 2 r0, seed 3 r1
  EXPECT_EQ(dec.paired.both_failed, 1);
  EXPECT_DOUBLE_EQ(dec.paired.mcnemar_p, McNemarExactP(1, 2));
  EXPECT_EQ(dec.a.successes, 15);
  EXPECT_EQ(dec.b.successes, 16);
  EXPECT_NEAR(dec.b.success_rate, 16.0 / 18, 1e-12);
  EXPECT_LT(dec.b.ci95_low, dec.b.success_rate);
  ASSERT_EQ(dec.discordant.size(), 3u);
  EXPECT_EQ(dec.discordant[0].seed, 2);
  EXPECT_EQ(dec.discordant[0].repeat, 0);
  EXPECT_FALSE(dec.discordant[0].a_succeeded);
  EXPECT_EQ(dec.discordant[0].failure, "tilt");  // A's failure: the failing side's
  EXPECT_EQ(dec.discordant[2].seed, 5);
  EXPECT_TRUE(dec.discordant[2].a_succeeded);
  EXPECT_EQ(dec.discordant[2].failure, "body_contact");  // B's
  EXPECT_EQ(c[1].controller, "kinocentroidal");
  EXPECT_EQ(c[1].paired.both_succeeded, 18);
  EXPECT_DOUBLE_EQ(c[1].paired.mcnemar_p, 1.0);
}

TEST(CampaignComparison, EpisodesWithoutAPartnerAreCountedAndLeftOut) {
  // A: a finished campaign of seeds 0-3; B: a reduced one (seeds 0-1) with one controller only.
  std::vector<Episode> a, b;
  for (int64_t seed = 0; seed < 4; ++seed) {
    a.push_back(Ep("decomposition", seed, 0, seed != 3));
    a.push_back(Ep("kinocentroidal", seed, 0, true));
  }
  b.push_back(Ep("decomposition", 0, 0, true));
  b.push_back(Ep("decomposition", 1, 0, true));
  b.push_back(Ep("decomposition", 7, 0, false));
  std::string error;
  const auto c = CompareCampaigns(a, b, &error);
  ASSERT_EQ(c.size(), 1u) << error;  // the baseline is only in A: nothing to pair
  EXPECT_EQ(c[0].paired.pairs, 2);
  EXPECT_EQ(c[0].unpaired_a, 2);  // seeds 2 and 3 (3 failed in A: not counted against B)
  EXPECT_EQ(c[0].unpaired_b, 1);  // seed 7
  EXPECT_EQ(c[0].a.episodes, 2);
  EXPECT_EQ(c[0].a.successes, 2);
  EXPECT_TRUE(c[0].discordant.empty());
}

TEST(CampaignComparison, RefusesCampaignsThatAreNotOfTheSameEpisodes) {
  std::string error;
  std::vector<Episode> a{Ep("decomposition", 0, 0, true)}, b{Ep("decomposition", 0, 0, true)};
  b[0].perturbation = "another draw";
  EXPECT_TRUE(CompareCampaigns(a, b, &error).empty());
  EXPECT_NE(error.find("decomposition seed 0 repeat 0"), std::string::npos) << error;
  EXPECT_NE(error.find("not the same trial"), std::string::npos) << error;

  error.clear();
  b = {Ep("decomposition", 0, 0, true)};
  b[0].world = "ideal";
  EXPECT_TRUE(CompareCampaigns(a, b, &error).empty());
  EXPECT_NE(error.find("ideal world"), std::string::npos) << error;

  error.clear();
  b = {Ep("decomposition", 0, 0, true)};
  b[0].duration_s = 20;
  EXPECT_TRUE(CompareCampaigns(a, b, &error).empty());
  EXPECT_NE(error.find("another campaign"), std::string::npos) << error;

  error.clear();
  b = {Ep("kinocentroidal", 0, 0, true)};
  EXPECT_TRUE(CompareCampaigns(a, b, &error).empty());
  EXPECT_NE(error.find("no controller in common"), std::string::npos) << error;

  error.clear();
  EXPECT_TRUE(CompareCampaigns(a, {}, &error).empty());
  EXPECT_NE(error.find("campaign B has no episodes"), std::string::npos) << error;
}

TEST(CampaignComparison, TheJsonCarriesBothSidesTheCountsAndTheDiscordantEpisodes) {
  std::vector<Episode> a{Ep("decomposition", 0, 0, true), Ep("decomposition", 1, 0, false)};
  std::vector<Episode> b{Ep("decomposition", 0, 0, true), Ep("decomposition", 1, 0, true)};
  std::string error;
  const auto c = CompareCampaigns(a, b, &error);
  ASSERT_EQ(c.size(), 1u) << error;
  const std::string text = ComparisonJson({"out/off", record::Json::array()},
                                          {"out/on", record::Json::array({"wbc_late_lift_off_force=30"})}, c);
  const auto j = ParseJsonObject(text, &error);
  ASSERT_TRUE(j) << error << "\n" << text;
  EXPECT_EQ(Text(*j, "bench"), "terrain-compare");
  EXPECT_EQ((*j)["a"]["folder"], "out/off");
  EXPECT_EQ((*j)["b"]["variables"][0], "wbc_late_lift_off_force=30");
  const auto& dec = (*j)["controllers"][0];
  EXPECT_EQ(Text(dec, "name"), "decomposition");
  EXPECT_EQ(Number(dec, "pairs"), 2);
  EXPECT_EQ(Number(dec, "a_successes"), 1);
  EXPECT_EQ(Number(dec, "b_successes"), 2);
  EXPECT_EQ(Number(dec, "only_a"), 0);
  EXPECT_EQ(Number(dec, "only_b"), 1);
  EXPECT_EQ(Number(dec, "mcnemar_p"), 1);
  ASSERT_EQ(dec["discordant"].size(), 1u);
  EXPECT_EQ(Number(dec["discordant"][0], "seed"), 1);
  EXPECT_EQ(Text(dec["discordant"][0], "succeeded"), "b");
  EXPECT_EQ(Text(dec["discordant"][0], "failure"), "tilt");
}

// The command on two folders written by EpisodeToJson, as a campaign writes them.
TEST(CampaignComparisonCommand, PrintsThePairedTableAndRefusesAnotherCampaignWithExitTwo) {
  const fs::path dir = fs::path(std::getenv("LOCOMANIP_TEST_DIR")) / "campaign_comparison_command";
  fs::remove_all(dir);
  fs::create_directories(dir / "off");
  fs::create_directories(dir / "on");
  fs::create_directories(dir / "ideal");
  const auto write = [](const fs::path& path, const std::vector<Episode>& episodes) {
    std::ofstream out(path);
    for (const Episode& e : episodes) out << EpisodeToJson(e) << "\n";
  };
  write(dir / "off/episodes.jsonl", {Ep("decomposition", 92, 0, false), Ep("decomposition", 93, 0, true)});
  write(dir / "on/episodes.jsonl", {Ep("decomposition", 92, 0, true), Ep("decomposition", 93, 0, true)});
  std::ofstream(dir / "on/summary.json")
      << R"({"bench": "terrain", "variables": ["wbc_late_lift_off_force=30"]})";
  Episode ideal = Ep("decomposition", 92, 0, true);
  ideal.world = "ideal";
  write(dir / "ideal/episodes.jsonl", {ideal});
  const std::string bin = std::string(std::getenv("LOCOMANIP_BIN_DIR")) + "/locomanip-bench-terrain compare ";

  const auto ok = test::RunShell(bin + (dir / "off").string() + " " + (dir / "on").string());
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("(variables: wbc_late_lift_off_force=30)"), std::string::npos) << ok.output;
  EXPECT_NE(ok.output.find("(variables: unknown (no summary.json))"), std::string::npos) << ok.output;
  EXPECT_NE(ok.output.find("decomposition seed 92 repeat 0: only B succeeded; A failed: tilt at x = 4 m"),
            std::string::npos)
      << ok.output;

  const auto json =
      test::RunShell(bin + "--json " + (dir / "off").string() + " " + (dir / "on").string(), true);
  EXPECT_EQ(json.exit_code, 0);
  std::string error;
  const auto j = ParseJsonObject(json.output, &error);
  ASSERT_TRUE(j) << error << "\n" << json.output;
  EXPECT_EQ(Number((*j)["controllers"][0], "only_b"), 1);

  const auto refused = test::RunShell(bin + (dir / "off").string() + " " + (dir / "ideal").string());
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("is of another campaign"), std::string::npos) << refused.output;
  const auto missing = test::RunShell(bin + (dir / "off").string() + " " + (dir / "nowhere").string());
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find("does not exist"), std::string::npos) << missing.output;
}

}  // namespace
}  // namespace locomanip::tools::bench
