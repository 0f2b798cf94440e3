// The process-free parts of `locomanip bench terrain` (tools/bench/terrain_bench.hpp): seed sets and shards, the flat
// JSON reader, the classification of an episode from the simulator's summary and series, the episode line round
// trip and the campaign summary (success rate, Wilson interval, the Fig. 6 curve).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <set>
#include <stdexcept>

#include "tools/bench/terrain_bench.hpp"
#include "tools/common/scheduled_kill.hpp"

namespace locomanip::tools::bench {
namespace {

TEST(TerrainBench, KillSpecIsAFixedTimeOrAGoldenRatioSpreadOverARange) {
  const KillSpec fixed = ParseKillSpec("nmpc@9.5");
  EXPECT_EQ(fixed.process, "nmpc");
  EXPECT_EQ(KillTime(fixed, 0), 9.5);
  EXPECT_EQ(KillTime(fixed, 17), 9.5);
  const KillSpec range = ParseKillSpec("nmpc@6:20");
  // 20 consecutive seeds: every time inside the range, and every 1.4 s slice of it (a tenth) gets one or
  // more.
  std::vector<int> slices(10, 0);
  for (int64_t seed = 0; seed < 20; ++seed) {
    const double t = KillTime(range, seed);
    ASSERT_GE(t, 6.0);
    ASSERT_LT(t, 20.0);
    ++slices[static_cast<std::size_t>((t - 6.0) / 1.4)];
  }
  for (int n : slices) EXPECT_GE(n, 1);
  EXPECT_EQ(KillTime(range, 5), KillTime(range, 5)) << "deterministic";
  for (const char* bad : {"nmpc", "@3", "nmpc@", "nmpc@x", "nmpc@5:5", "nmpc@6:2", "nmpc@-1", "nmpc@1:"})
    EXPECT_THROW(ParseKillSpec(bad), std::invalid_argument) << bad;
}

TEST(TerrainBenchSeeds, RangesListsAndErrors) {
  EXPECT_EQ(ParseSeeds("0:3"), (std::vector<int64_t>{0, 1, 2}));
  EXPECT_EQ(ParseSeeds("7"), (std::vector<int64_t>{7}));
  EXPECT_EQ(ParseSeeds("5:7, 0:2,6"), (std::vector<int64_t>{0, 1, 5, 6}));
  EXPECT_EQ(FormatSeeds({0, 1, 2, 5, 7, 8}), "0:3,5,7:9");
  EXPECT_EQ(FormatSeeds(ParseSeeds("0:200")), "0:200");
  for (const char* bad : {"", "3:3", "5:2", "a:b", "-1", "1:x", "1.5"}) {
    try {
      ParseSeeds(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("seeds '"), std::string::npos) << e.what();
    }
  }
}

TEST(TerrainBenchSeeds, ShardsPartitionTheSeeds) {
  const auto seeds = ParseSeeds("0:10");
  std::multiset<int64_t> all;
  for (int i = 0; i < 3; ++i) {
    const auto part = ShardSeeds(seeds, ParseShard(std::to_string(i) + "/3"));
    EXPECT_GE(part.size(), 3u);
    all.insert(part.begin(), part.end());
  }
  EXPECT_EQ(std::vector<int64_t>(all.begin(), all.end()), seeds);  // each seed exactly once
  EXPECT_EQ(ShardSeeds(seeds, ParseShard("1/2")), (std::vector<int64_t>{1, 3, 5, 7, 9}));
  for (const char* bad : {"2/2", "1", "-1/2", "0/0", "a/b"}) EXPECT_THROW(ParseShard(bad), std::invalid_argument) << bad;
}

TEST(TerrainBenchJson, FlatObjectsEscapesNestedAndLenient) {
  std::string error;
  auto j = ParseJsonObject(
      R"({"a": 1.5e0, "s": "x\"y\\z\u00e9", "t": true, "n": null, "o": {"k": [1, "}"]}, "z": -2})", &error);
  ASSERT_TRUE(j) << error;
  EXPECT_EQ(Number(*j, "a"), 1.5);
  EXPECT_EQ(NumberText(*j, "a"), "1.5");  // the shortest text of the same double
  EXPECT_EQ(Text(*j, "s"), "x\"y\\z\xc3\xa9");
  EXPECT_TRUE(Bool(*j, "t"));
  EXPECT_TRUE(std::isnan(Number(*j, "n")));
  EXPECT_EQ(record::DumpJson(j->at("o")), R"({"k":[1,"}"]})");
  EXPECT_EQ(Number(*j, "z"), -2);
  EXPECT_FALSE(ParseJsonObject(R"({"a": 1)", &error));
  const auto cut = ParseJsonObject(R"({"a": 1, "p": {"x": 2}
)",
                                   &error, /*lenient=*/true);
  ASSERT_TRUE(cut) << error;
  EXPECT_EQ(Number(*cut, "a"), 1);
  EXPECT_FALSE(ParseJsonObject("[1]", &error));
  EXPECT_FALSE(ParseJsonObject(R"({"a": tru})", &error));
  EXPECT_NE(error.find("offset 9:"), std::string::npos) << error;
  EXPECT_FALSE(ParseJsonObject(R"({"a": 1, "b")", &error, /*lenient=*/true)) << "cut inside a member";
  EXPECT_FALSE(ParseJsonObject("\"text\"", &error, /*lenient=*/true));
  EXPECT_NE(error.find("expected a JSON object"), std::string::npos) << error;
}

record::Json Sim(const std::string& extra) {
  std::string error;
  auto j = ParseJsonObject(R"({"sim_time_s": 30.001, "distance_m": )" + extra, &error);
  EXPECT_TRUE(j) << error;
  return j ? *j : record::Json{};
}

Series Path() {
  Series s;
  for (int k = 0; k <= 1500; ++k) {
    const double t = 0.02 * k;
    s.t.push_back(t);
    s.x.push_back(t < 5 ? 0 : 0.4 * (t - 5));
    s.z.push_back(0.3);
    s.roll.push_back(0);
    s.pitch.push_back(t >= 12.29 ? 0.9 : 0.1);
    s.solve_ms.push_back(20);
  }
  return s;
}

const CampaignSpec kSpec{"trot_blocks", 30, 10};

TEST(TerrainBenchEpisode, SuccessShortFallAndFault) {
  std::string error;
  const record::Json run_ok{};
  const Series path = Path();
  auto ok = ClassifyEpisode(3, "decomposition", kSpec,
                            Sim(R"(10.61234567, "fell": false, "scenario": "trot_blocks", "nmpc_status_counts": "1:100,3:2,8:1"})"),
                            run_ok, &path, &error);
  ASSERT_TRUE(ok) << error;
  EXPECT_TRUE(ok->success);
  EXPECT_EQ(ok->failure, "");
  EXPECT_EQ(ok->nmpc_deadline_hits, 3);
  EXPECT_EQ(ok->distance_text, "10.61234567");

  auto shorter = ClassifyEpisode(4, "decomposition", kSpec, Sim(R"(9.5, "fell": false})"), run_ok, &path, &error);
  ASSERT_TRUE(shorter) << error;
  EXPECT_FALSE(shorter->success);
  EXPECT_EQ(shorter->failure, "short");
  EXPECT_NE(shorter->failure_reason.find("9.50 m of 10.0 m"), std::string::npos) << shorter->failure_reason;

  // A tilt fall at t = 12.3 s: x from the series (0.4 m/s from 5 s → 2.92 m), the pitch named, every bound listed.
  auto fall = ClassifyEpisode(5, "decomposition", kSpec,
                              Sim(R"(3.1, "fell": true, "fall_time_s": 12.3, "fell_tilt": true, "fell_body_contact": true,
                                   "fell_low_base": false, "fall_roll_pitch_rad": 0.8, "max_abs_pitch_rad": 1.4})"),
                              run_ok, &path, &error);
  ASSERT_TRUE(fall) << error;
  EXPECT_FALSE(fall->success);
  EXPECT_EQ(fall->failure, "tilt");
  EXPECT_NEAR(fall->failure_x_m, 2.92, 1e-9);
  EXPECT_NEAR(fall->reached_m, 2.92, 1e-9);
  EXPECT_EQ(fall->failure_t_s, 12.3);
  EXPECT_EQ(fall->fall_bounds, "tilt,body_contact");
  EXPECT_NE(fall->failure_reason.find("tilt: |pitch| 0.90 rad > 0.80 rad at x = 2.92 m, t = 12.30 s"),
            std::string::npos)
      << fall->failure_reason;

  // Body contact only (the series shows neither tilt nor a low trunk).
  auto contact = ClassifyEpisode(6, "decomposition", kSpec,
                                 Sim(R"(1.0, "fell": true, "fall_time_s": 8.0, "fell_body_contact": true})"), run_ok,
                                 &path, &error);
  ASSERT_TRUE(contact) << error;
  EXPECT_EQ(contact->failure, "body_contact");
  EXPECT_NE(contact->failure_reason.find("body-ground contact"), std::string::npos);

  // A stack fault that cut the run short is a failure; a cut-short run without a fault is an error (no result).
  auto run_fault =
      *ParseJsonObject(R"({"faulted": true, "fault_reason": "nmpc: hang", "ran_s": 14.2})", &error);
  auto fault = ClassifyEpisode(7, "decomposition", kSpec, Sim(R"(4.0, "fell": false})"), run_fault, &path, &error);
  ASSERT_TRUE(fault) << error;
  EXPECT_EQ(fault->failure, "fault");
  EXPECT_NE(fault->failure_reason.find("nmpc: hang"), std::string::npos);
  // A hang detected on the wall clock (an overloaded machine) is not a controller result: an error, run again.
  auto run_hung = *ParseJsonObject(
      R"({"faulted": true, "fault_reason": "sim is hung: heartbeat stopped for 3911.7 ms"})", &error);
  EXPECT_FALSE(ClassifyEpisode(7, "decomposition", kSpec,
                               Sim(R"(4.0, "fell": true, "fall_time_s": 8.0, "fell_body_contact": true})"), run_hung,
                               &path, &error));
  EXPECT_NE(error.find("wall-clock fault"), std::string::npos) << error;
  auto run_nodata = *ParseJsonObject(
      R"({"faulted": true, "fault_reason": "channel go2.state (written by go2-driver) has no data", "ran_s": 0.02})",
      &error);
  EXPECT_FALSE(ClassifyEpisode(7, "decomposition", kSpec, Sim(R"(0.0, "fell": false})"), run_nodata, &path, &error));
  EXPECT_NE(error.find("wall-clock fault"), std::string::npos) << error;
  // A process restarted by the supervisor without a fault (the NMPC's wall-clock hang timeout on a loaded
  // machine): an error, naming it; restarts of 0 are not.
  auto run_restarted = *ParseJsonObject(
      R"({"faulted": false, "ran_s": 30, "processes": {"sim": {"restarts": 0, "state": "running"}, )"
      R"("nmpc": {"restarts": 3, "state": "failed", "cycles": 127}, "controller": {"restarts": 0}}})",
      &error);
  EXPECT_EQ(RestartedProcesses(run_restarted), "nmpc 3x");
  EXPECT_EQ(RestartedProcesses(run_restarted, "nmpc"), "nmpc 2x")
      << "one restart of a killed process is expected";
  EXPECT_FALSE(ClassifyEpisode(7, "kinocentroidal", kSpec, Sim(R"(10.03, "fell": false})"), run_restarted, &path,
                               &error));
  EXPECT_NE(error.find("restarted by the supervisor"), std::string::npos) << error;
  EXPECT_NE(error.find("nmpc 3x"), std::string::npos) << error;
  auto run_no_restart = *ParseJsonObject(
      R"({"faulted": false, "ran_s": 30, "processes": {"sim": {"restarts": 0}, "nmpc": {"restarts": 0}}})",
      &error);
  EXPECT_EQ(RestartedProcesses(run_no_restart), "");
  // --kill nmpc: the one restart that follows is the experiment, a second one is not.
  auto run_killed = *ParseJsonObject(
      R"({"faulted": false, "ran_s": 30, "processes": {"sim": {"restarts": 0}, "nmpc": {"restarts": 1}}})",
      &error);
  EXPECT_EQ(NotAControllerResult(false, "", run_killed, "nmpc"), "");
  EXPECT_NE(NotAControllerResult(false, "", run_killed), "");
  EXPECT_TRUE(ClassifyEpisode(7, "kinocentroidal", kSpec, Sim(R"(12.0, "fell": false})"), run_no_restart, &path,
                              &error))
      << error;
  // The rule itself, shared with the robustness bench's JudgeTrial: a crash is a result, a wall-clock fault or a
  // restart is not, and the reason names which.
  EXPECT_EQ(NotAControllerResult(true, "nmpc: hang", run_fault), "");
  EXPECT_EQ(NotAControllerResult(false, "", run_no_restart), "");
  EXPECT_NE(NotAControllerResult(true, "sim is hung: heartbeat stopped for 3911.7 ms", run_hung).find("wall-clock"),
            std::string::npos);
  EXPECT_NE(NotAControllerResult(false, "", run_restarted).find("restarted by the supervisor"), std::string::npos);
  auto run_cut = *ParseJsonObject(R"({"faulted": false, "ran_s": 14.2})", &error);
  EXPECT_FALSE(ClassifyEpisode(8, "decomposition", kSpec, Sim(R"(4.0, "fell": false})"), run_cut, &path, &error));
  EXPECT_NE(error.find("stopped at t = 14.20 s"), std::string::npos) << error;
  auto run_setup = *ParseJsonObject(R"({"setup_error": "the stack did not leave STARTING"})", &error);
  EXPECT_FALSE(ClassifyEpisode(9, "decomposition", kSpec, Sim(R"(0, "fell": false})"), run_setup, &path, &error));
  EXPECT_FALSE(ClassifyEpisode(9, "decomposition", kSpec, record::Json{}, run_ok, &path, &error));
}

TEST(TerrainBenchEpisode, LineRoundTripKeepsTheSimulatorsDigits) {
  std::string error;
  const Series path = Path();
  auto e = ClassifyEpisode(11, "decomposition", kSpec,
                           Sim(R"(3.123456789, "fell": true, "fall_time_s": 12.3, "fell_tilt": true,
                                  "nmpc_iteration_counts": "2:57,3:971", "nmpc_ms_per_iteration_p50": 4.25})"),
                           {}, &path, &error);
  ASSERT_TRUE(e) << error;
  EXPECT_EQ(e->nmpc_iteration_counts, "2:57,3:971");
  EXPECT_EQ(e->nmpc_ms_per_iteration_p50, 4.25);
  e->run_dir = "runs/decomposition/seed_000011";
  const std::string line = EpisodeToJson(*e);
  EXPECT_NE(line.find("\"distance_m\":3.123456789,"), std::string::npos) << line;
  EXPECT_EQ(line.find('\n'), std::string::npos);
  auto back = EpisodeFromJson(line, &error);
  ASSERT_TRUE(back) << error;
  EXPECT_EQ(back->seed, 11);
  EXPECT_EQ(back->distance_text, "3.123456789");
  EXPECT_EQ(back->failure, "tilt");
  EXPECT_EQ(back->failure_reason, e->failure_reason);
  EXPECT_EQ(back->run_dir, e->run_dir);
  EXPECT_EQ(back->nmpc_iteration_counts, "2:57,3:971");
  EXPECT_EQ(back->nmpc_ms_per_iteration_p50, 4.25);
  EXPECT_EQ(EpisodeToJson(*back), line);
  EXPECT_FALSE(EpisodeFromJson(line.substr(0, line.size() / 2), &error));  // a line cut by a crash
}

TEST(TerrainBenchEpisode, DamagedCountsAreRefusedOrSaturateNeverOverflow) {
  // Found by fuzzing: converting an out-of-range double to int64_t, and summing status counts, were undefined.
  std::string error;
  const Series path = Path();
  auto e = ClassifyEpisode(
      12, "decomposition", kSpec,
      Sim(R"(10.5, "fell": false, "nmpc_status_counts": "3:9223372036854775807,8:9223372036854775807,8:-5"})"), {},
      &path, &error);
  ASSERT_TRUE(e) << error;
  EXPECT_EQ(e->nmpc_deadline_hits, int64_t{1} << 53);  // saturated where a double still counts exactly
  const std::string line = EpisodeToJson(*e);
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"\"seed\":12", "\"seed\":1e300"},
           {"\"seed\":12", "\"seed\":-1"},
           {"\"seed\":12", "\"seed\":1.5e19"}}) {
    std::string bad = line;
    bad.replace(bad.find(from), from.size(), to);
    EXPECT_FALSE(EpisodeFromJson(bad, &error)) << bad;
    EXPECT_EQ(error, "bad seed");
  }
  std::string bad = line;
  const std::string hits = "\"nmpc_deadline_hits\":" + std::to_string(e->nmpc_deadline_hits);
  ASSERT_NE(bad.find(hits), std::string::npos) << line;
  bad.replace(bad.find(hits), hits.size(), "\"nmpc_deadline_hits\":1e300");
  EXPECT_FALSE(EpisodeFromJson(bad, &error));
  EXPECT_EQ(error, "bad nmpc_deadline_hits");
}

TEST(TerrainBenchSummary, RateIntervalCurveAndFailures) {
  std::vector<Episode> eps;
  for (int i = 0; i < 10; ++i) {
    Episode e;
    e.seed = i;
    e.controller = "decomposition";
    e.success = i < 8;
    e.distance_m = e.success ? 10.5 : 4.0;
    e.reached_m = e.success ? 10.5 : (i == 8 ? 2.2 : 6.1);
    e.failure = e.success ? "" : (i == 8 ? "tilt" : "short");
    e.nmpc_solve_ms_p50 = 20 + i;
    e.nmpc_solve_ms_p99 = 40;
    e.nmpc_solve_ms_max = 50 + i;
    eps.push_back(e);
  }
  const auto s = Summarize("decomposition", eps, 10);
  EXPECT_EQ(s.episodes, 10);
  EXPECT_EQ(s.successes, 8);
  EXPECT_DOUBLE_EQ(s.success_rate, 0.8);
  EXPECT_NEAR(s.ci95_low, 0.490, 1e-3);  // Wilson, 8/10
  EXPECT_NEAR(s.ci95_high, 0.943, 1e-3);
  EXPECT_EQ(s.failures.at("tilt"), 1);
  EXPECT_EQ(s.failures.at("short"), 1);
  EXPECT_EQ(s.failures.at("fault"), 0);
  EXPECT_EQ(s.nmpc_solve_ms_p50, 24);
  EXPECT_EQ(s.nmpc_solve_ms_max, 59);
  ASSERT_EQ(s.success_vs_distance.size(), 21u);
  EXPECT_EQ(s.success_vs_distance.front(), std::make_pair(0.0, 1.0));
  EXPECT_EQ(s.success_vs_distance[5], std::make_pair(2.5, 0.9));
  EXPECT_EQ(s.success_vs_distance[13], std::make_pair(6.5, 0.8));
  EXPECT_EQ(s.success_vs_distance.back(), std::make_pair(10.0, 0.8));
  const std::string json = SummaryJson(kSpec, eps, {{"missing_seeds", "\"\""}});
  std::string error;
  auto top = ParseJsonObject(json, &error);
  ASSERT_TRUE(top) << error;
  EXPECT_EQ(Text(*top, "bench"), "terrain");
  EXPECT_EQ(Text(*top, "seeds"), "0:10");
  EXPECT_EQ(Number(*top, "episodes"), 10);
  EXPECT_EQ(Text(*top, "missing_seeds"), "");
  EXPECT_NE(record::DumpJson(top->at("controllers"))
                .find(R"("name":"decomposition","episodes":10,"successes":8,"success_rate":0.8)"),
            std::string::npos)
      << json;
  EXPECT_NE(record::DumpJson(top->at("failed")).find(R"("seed":8,"repeat":0,"failure":"tilt")"),
            std::string::npos)
      << json;
}

}  // namespace
}  // namespace locomanip::tools::bench
