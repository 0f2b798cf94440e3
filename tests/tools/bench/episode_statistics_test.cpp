// The statistics of bench terrain's campaigns (tools/bench/episode_statistics.hpp): the perturbed repeats'
// draw, McNemar's exact test, the paired comparison and the per-seed consistency, and how summary.json
// carries them.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "tools/bench/episode_statistics.hpp"
#include "tools/bench/terrain_bench.hpp"

namespace locomanip::tools::bench {
namespace {

Episode Ep(const std::string& controller, int64_t seed, int repeat, bool success) {
  Episode e;
  e.controller = controller;
  e.seed = seed;
  e.repeat = repeat;
  e.success = success;
  e.distance_m = success ? 11 : 3;
  e.reached_m = e.distance_m;
  e.failure = success ? "" : "tilt";
  return e;
}

TEST(PerturbedRepeats, DrawsAreBoundedDeterministicDistinctAndSpreadOverTheirRange) {
  const PerturbationBounds b;
  EXPECT_DOUBLE_EQ(b.position_m, 1e-3);
  EXPECT_NEAR(b.angle_rad, 0.2 * M_PI / 180, 1e-15);
  EXPECT_DOUBLE_EQ(b.command_offset_s, 5e-3);
  std::set<std::string> seen;
  double max_dx = 0, max_yaw = 0, max_onset = 0, sum_dx = 0, sum_dx2 = 0;
  int n = 0;
  for (int64_t seed = 0; seed < 200; ++seed) {
    for (int r = 0; r < 5; ++r) {
      const Perturbation p = DrawPerturbation(seed, r);
      for (double v : {p.base_dx_m, p.base_dy_m}) EXPECT_LE(std::abs(v), b.position_m);
      for (double v : {p.roll_rad, p.pitch_rad, p.yaw_rad}) EXPECT_LE(std::abs(v), b.angle_rad);
      EXPECT_LE(std::abs(p.command_offset_s), b.command_offset_s);
      // A function of (seed, repeat) only: the same draw for every controller and every invocation.
      EXPECT_EQ(DrawPerturbation(seed, r).InitialPoseArgument(), p.InitialPoseArgument());
      EXPECT_TRUE(seen.insert(p.Describe()).second) << "seed " << seed << " repeat " << r;
      max_dx = std::max(max_dx, std::abs(p.base_dx_m));
      max_yaw = std::max(max_yaw, std::abs(p.yaw_rad));
      max_onset = std::max(max_onset, std::abs(p.command_offset_s));
      sum_dx += p.base_dx_m;
      sum_dx2 += p.base_dx_m * p.base_dx_m;
      ++n;
    }
  }
  // Uniform on ±bound: the extremes come close to the bound, the mean is near 0, the variance near bound²/3
  // (1000 draws: the standard error of the variance is about 3 % of it).
  EXPECT_GT(max_dx, 0.99 * b.position_m);
  EXPECT_GT(max_yaw, 0.99 * b.angle_rad);
  EXPECT_GT(max_onset, 0.99 * b.command_offset_s);
  EXPECT_NEAR(sum_dx / n, 0.0, 0.1 * b.position_m);
  EXPECT_NEAR(sum_dx2 / n, b.position_m * b.position_m / 3, 0.1 * b.position_m * b.position_m / 3);
}

TEST(PerturbedRepeats, ArgumentsAreWhatTheSimulatorAndTheTeleopParse) {
  Perturbation p;
  p.base_dx_m = 0.0005;
  p.base_dy_m = -0.001;
  p.roll_rad = 0.001;
  p.pitch_rad = 0;
  p.yaw_rad = -0.002;
  p.command_offset_s = 0.004;
  EXPECT_EQ(p.InitialPoseArgument(), "0.00050000000000000001,-0.001,0.001,0,-0.002");
  EXPECT_EQ(p.CommandOffsetArgument(), "0.0040000000000000001");
  EXPECT_EQ(p.Describe(), "0.5000,-1.0000,0.0573,0.0000,-0.1146,4.0000");
}

TEST(McNemar, ExactTwoSidedPValues) {
  EXPECT_DOUBLE_EQ(McNemarExactP(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(McNemarExactP(3, 3), 1.0);         // 2 · P(X ≤ 3 | 6) = 2 · 42/64 > 1
  EXPECT_NEAR(McNemarExactP(0, 6), 2.0 / 64, 1e-12);  // both orders give the same p
  EXPECT_NEAR(McNemarExactP(6, 0), 2.0 / 64, 1e-12);
  EXPECT_NEAR(McNemarExactP(1, 9), 2.0 * 11 / 1024, 1e-12);
  EXPECT_NEAR(McNemarExactP(2, 8), 2.0 * 56 / 1024, 1e-12);
  // Large counts stay finite (2^-n underflows a double beyond n ≈ 1074): 600 against 0 is astronomically
  // small.
  const double p = McNemarExactP(0, 1200);
  EXPECT_GE(p, 0.0);
  EXPECT_LT(p, 1e-300);
  EXPECT_NEAR(McNemarExactP(600, 600), 1.0, 1e-12);
  EXPECT_NEAR(McNemarExactP(560, 640), 0.0225366276, 1e-9);  // exact, from integer binomial sums (Python)
}

TEST(PairedComparison, PairsOnSeedAndRepeatAndIgnoresTheUnpaired) {
  std::vector<Episode> eps;
  // (seed, repeat): decomposition ok / baseline ok
  eps.push_back(Ep("decomposition", 0, 0, true));
  eps.push_back(Ep("kinocentroidal", 0, 0, true));  // both
  eps.push_back(Ep("decomposition", 0, 1, true));
  eps.push_back(Ep("kinocentroidal", 0, 1, false));  // only first
  eps.push_back(Ep("decomposition", 1, 0, false));
  eps.push_back(Ep("kinocentroidal", 1, 0, true));  // only second
  eps.push_back(Ep("decomposition", 1, 1, false));
  eps.push_back(Ep("kinocentroidal", 1, 1, false));  // neither
  eps.push_back(Ep("decomposition", 2, 0, true));    // no partner: left out
  eps.push_back(Ep("kinocentroidal", 3, 0, false));  // no partner
  const PairedComparison p = ComparePaired(eps, "decomposition", "kinocentroidal");
  EXPECT_EQ(p.pairs, 4);
  EXPECT_EQ(p.both_succeeded, 1);
  EXPECT_EQ(p.only_first, 1);
  EXPECT_EQ(p.only_second, 1);
  EXPECT_EQ(p.both_failed, 1);
  EXPECT_DOUBLE_EQ(p.mcnemar_p, 1.0);

  const SeedConsistency d = ConsistencyPerSeed(eps, "decomposition");
  EXPECT_EQ(d.seeds, 3);
  EXPECT_EQ(d.always, 2);  // seeds 0 and 2
  EXPECT_EQ(d.never, 1);   // seed 1
  EXPECT_EQ(d.mixed, 0);
  EXPECT_EQ(d.max_repeats, 2);
  const SeedConsistency k = ConsistencyPerSeed(eps, "kinocentroidal");
  EXPECT_EQ(k.seeds, 3);
  EXPECT_EQ(k.mixed, 2);  // seeds 0 and 1
  EXPECT_EQ(k.never, 1);  // seed 3
}

TEST(PairedComparison, TheSummaryCarriesThePairedObjectAndTheRepeats) {
  std::vector<Episode> eps;
  for (int64_t seed = 0; seed < 8; ++seed) {
    eps.push_back(Ep("decomposition", seed, 0, true));
    eps.push_back(Ep("kinocentroidal", seed, 0, seed < 2));
  }
  CampaignSpec spec;
  spec.scenario = "trot_blocks";
  const std::string json = SummaryJson(spec, eps, {});
  std::string error;
  const auto top = ParseJsonObject(json, &error);
  ASSERT_TRUE(top) << error;
  ASSERT_TRUE(top->count("paired")) << json;
  const std::string paired = record::DumpJson(top->at("paired"));
  for (const char* key : {"\"first\":\"decomposition\"", "\"second\":\"kinocentroidal\"", "\"pairs\":8",
                          "\"only_first\":6", "\"only_second\":0", "\"mcnemar_p\":0.03125"})
    EXPECT_NE(paired.find(key), std::string::npos) << key << " in " << paired;
  EXPECT_NE(record::DumpJson(top->at("controllers")).find("\"per_seed\":{\"seeds\":8,\"always\":8"),
            std::string::npos)
      << json;
  EXPECT_NE(record::DumpJson(top->at("failed")).find("\"seed\":2,\"repeat\":0"), std::string::npos) << json;
  // One controller: no paired object.
  eps.resize(1);
  const auto one = ParseJsonObject(SummaryJson(spec, eps, {}), &error);
  ASSERT_TRUE(one) << error;
  EXPECT_EQ(one->count("paired"), 0u);
}

TEST(PerturbedRepeats, EpisodeLinesKeepRepeatAndPerturbationAndOldLinesReadAsRepeatZero) {
  Episode e = Ep("decomposition", 7, 2, true);
  e.scenario = "trot_blocks";
  e.duration_s = 30;
  e.success_distance_m = 10;
  e.perturbation = DrawPerturbation(7, 2).Describe();
  std::string error;
  const auto back = EpisodeFromJson(EpisodeToJson(e), &error);
  ASSERT_TRUE(back) << error;
  EXPECT_EQ(back->repeat, 2);
  EXPECT_EQ(back->perturbation, e.perturbation);
  // A line from before repeats existed.
  const auto old = EpisodeFromJson(
      R"({"seed":3,"controller":"decomposition","success":true,"distance_m":11,"duration_s":30,"success_distance_m":10})",
      &error);
  ASSERT_TRUE(old) << error;
  EXPECT_EQ(old->repeat, 0);
  EXPECT_EQ(old->perturbation, "");
  EXPECT_FALSE(EpisodeFromJson(
      R"({"seed":3,"repeat":-1,"controller":"d","success":true,"distance_m":11,"duration_s":30,"success_distance_m":10})",
      &error));
}

}  // namespace
}  // namespace locomanip::tools::bench
