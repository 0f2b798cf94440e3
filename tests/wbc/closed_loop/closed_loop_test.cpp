// The closed loop of the paper's decomposition stack on real processes: `locomanip run` with config/sim.yaml
// (simulator as the robot, both drivers, scripted teleop, estimator, 60 Hz NMPC (Ipopt), 500 Hz WBC) on the
// lockstep clock, judged by the simulator's ground truth (OUT/summary.json).
//
// Stability bounds (every test): no fall as the simulator defines it (trunk or arm touching the ground, |roll| or
// |pitch| > 0.8 rad, trunk below 0.12 m once it stood), and, tighter, |roll|, |pitch| ≤ 0.35 rad over the whole
// run. Velocity tracking: mean |v_cmd − v| over the time the command is nonzero ≤ 0.15 m/s (heading frame).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "read_file.hpp"
#include "stack_harness.hpp"

namespace locomanip::test {
namespace {

constexpr double kMaxTilt = 0.35;           // rad
constexpr double kMaxMeanSpeedError = 0.15;  // m/s

std::string Source() { return std::getenv("LOCOMANIP_SOURCE_DIR"); }



struct StackRun {
  std::string stack, out, summary, output;
  int exit_code = -1;
};

// `locomanip run` of config/sim.yaml with its own stack name and DDS domain.
std::string RunArgs(const std::string& name, const std::string& scenario, const std::string& teleop, double duration,
                    int seed, StackRun* run) {
  run->stack = "cl" + name + std::to_string(::getpid());
  run->out = "/tmp/locomanip_closed_loop_" + run->stack;
  run->summary = run->out + "/summary.json";
  const int domain = 20 + static_cast<int>(std::hash<std::string>{}(name) % 150);
  return BinDir() + "/locomanip run --config " + Source() + "/config/sim.yaml --stack " + run->stack +
         " --scenario " + Source() + "/config/scenarios/" + scenario + " --var teleop=" + Source() +
         "/config/teleop/" + teleop + " --var dds_domain=" + std::to_string(domain) + " --seed " +
         std::to_string(seed) + " --duration " + std::to_string(duration) + " --out " + run->out +
         " --summary-json " + run->summary;
}

StackRun RunStack(const std::string& name, const std::string& scenario, const std::string& teleop, double duration,
             int seed = 0) {
  StackRun run;
  const auto r = RunShell(RunArgs(name, scenario, teleop, duration, seed, &run));
  run.output = r.output;
  run.exit_code = r.exit_code;
  return run;
}

// The summary is read by other tools (the terrain campaign, scripts, jq): it must be valid JSON, not only contain the
// keys (a merge bug once left the top-level object unclosed and every flat key lookup still worked).
bool IsStrictJson(const std::string& path) {
  const std::string check = "/usr/bin/python3 -c 'import json, sys; json.load(open(sys.argv[1]))' ";
  return RunShell(check + path).exit_code == 0;
}

void ExpectStable(const StackRun& run, const std::string& json) {
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(IsStrictJson(run.summary)) << run.summary << " is not valid JSON:\n" << json;
  EXPECT_FALSE(JsonBool(json, "faulted")) << json;
  EXPECT_FALSE(JsonBool(json, "fell")) << "fell at t = " << JsonNumber(json, "fall_time_s") << " s\n"
                                       << run.output;
  EXPECT_LE(JsonNumber(json, "max_abs_roll_rad"), kMaxTilt);
  EXPECT_LE(JsonNumber(json, "max_abs_pitch_rad"), kMaxTilt);
  std::printf("[ result   ] %s: distance %.2f m, max roll %.3f pitch %.3f rad, mean |v err| %.3f m/s, "
              "NMPC valid %.1f %%, solve p50 %.1f p99 %.1f ms\n",
              run.stack.c_str(), JsonNumber(json, "distance_m"), JsonNumber(json, "max_abs_roll_rad"),
              JsonNumber(json, "max_abs_pitch_rad"), JsonNumber(json, "track_v_err_mean_mps"),
              100 * JsonNumber(json, "nmpc_valid_fraction"), JsonNumber(json, "nmpc_solve_ms_p50"),
              JsonNumber(json, "nmpc_solve_ms_p99"));
}

TEST(ClosedLoop, TrotsTenMetresOnFlatGroundAtHalfAMetrePerSecond) {
  // trot_forward: stand until 3 s, ramp to 0.5 m/s by 5 s, hold: 10 m take 22 s more.
  const StackRun run = RunStack("flat", "flat.yaml", "trot_forward.yaml", 27.0);
  const std::string json = ReadFile(run.summary);
  ExpectStable(run, json);
  EXPECT_GE(JsonNumber(json, "distance_m"), 10.0) << json;
  EXPECT_LE(JsonNumber(json, "track_v_err_mean_mps"), kMaxMeanSpeedError) << json;
}

TEST(ClosedLoop, TrotsTenMetresOverTheRandomBlocksOfAFixedSeed) {
  // Lying start: the stand controller raises the robot first, then the same reference as on flat ground.
  const StackRun run = RunStack("blocks", "trot_blocks.yaml", "trot_forward.yaml", 28.0, /*seed=*/3);
  const std::string json = ReadFile(run.summary);
  ExpectStable(run, json);
  EXPECT_EQ(JsonNumber(json, "blocks"), 20);
  EXPECT_GE(JsonNumber(json, "distance_m"), 10.0) << json;
  EXPECT_LE(JsonNumber(json, "track_v_err_mean_mps"), kMaxMeanSpeedError) << json;
}

TEST(ClosedLoop, TrotsInPlaceForTenSecondsWithAnUnmodelledOneKilogramPayloadInTheGripper) {
  const StackRun run = RunStack("payload", "payload_1kg.yaml", "stand.yaml", 13.0);
  const std::string json = ReadFile(run.summary);
  ExpectStable(run, json);
  EXPECT_LT(std::abs(JsonNumber(json, "distance_m")), 0.5) << "in place: " << json;
}

// Column `column` of the last row of the simulator's series.csv (tools/sim/README.md).
double LastSeriesValue(const StackRun& run, int column) {
  std::ifstream in(run.out + "/series.csv");
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  std::size_t at = 0;
  for (int c = 0; c < column && at != std::string::npos; ++c) at = last.find(',', at) + 1;
  return at == std::string::npos ? NAN : std::strtod(last.c_str() + at, nullptr);
}

TEST(ClosedLoop, TrotsInPlaceThroughAFiveSecondLateralPush) {
  const StackRun run = RunStack("push", "trot_push_lateral.yaml", "stand.yaml", 13.0);
  const std::string json = ReadFile(run.summary);
  ExpectStable(run, json);
  // The push acted: the in-place reference does not hold a position, so the robot gives way sideways (+y) while
  // it keeps trotting upright.
  const double y = LastSeriesValue(run, 9);
  std::printf("[ result   ] lateral displacement after the push: %.3f m\n", y);
  EXPECT_GT(y, 0.2);
}

TEST(ClosedLoop, LockstepRunsAreDeterministic) {
  // Same seed, same code → the same trajectory, sample for sample (the simulator's 50 Hz series).
  const StackRun a = RunStack("det", "trot_blocks.yaml", "trot_forward.yaml", 6.0, 5);
  const StackRun b = RunStack("det", "trot_blocks.yaml", "trot_forward.yaml", 6.0, 5);
  ASSERT_EQ(a.exit_code, 0) << a.output;
  ASSERT_EQ(b.exit_code, 0) << b.output;
  const std::string sa = ReadFile(a.out + "/series.csv"), sb = ReadFile(b.out + "/series.csv");
  ASSERT_GT(sa.size(), 1000u);
  EXPECT_EQ(sa, sb) << "the two runs differ";
}

TEST(ClosedLoop, WbcKeepsTheRobotUpWhenTheNmpcIsKilledMidTrot) {
  // SIGKILL of the NMPC at t = 9 s, trotting over seed 3's blocks at 0.5 m/s (`locomanip run --kill`). Until
  // session 12 this fell every time: the lost plan went to the stand controller mid-trot (issue #19 point 5;
  // before issue #20 fixed JsonBool the test passed vacuously). Now the WBC settles by itself
  // (wbc_mode_machine.hpp): the swings land, the trunk stops, and tracking resumes when the supervisor's
  // restarted NMPC plans again.
  StackRun run;
  const std::string cmd =
      RunArgs("kill", "trot_blocks.yaml", "trot_forward.yaml", 18.0, 3, &run) + " --kill nmpc@9";
  const auto r = RunShell(cmd);
  run.output = r.output;
  run.exit_code = r.exit_code;
  const std::string json = ReadFile(run.summary);
  ExpectStable(run, json);
  EXPECT_NE(json.find("\"kills\":[{\"process\":\"nmpc\",\"at_s\":9,\"sent\":true"), std::string::npos)
      << json;
  EXPECT_NE(json.find("\"final_mode\":\"RUNNING\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"nmpc\":{\"restarts\":1"), std::string::npos) << json;
  // The WBC's modes after the kill, from the stack log: settling (no usable plan), then tracking again, never
  // the stand controller's safe stance.
  const std::string log = ReadFile(run.out + "/stack.log");
  // The NMPC's kill, not another process's: on an overloaded machine the supervisor's wall-clock hang check
  // may kill and restart a starved process too (ARCHITECTURE.md, "Clocks and determinism").
  const auto nmpc_line = log.find("nmpc (pid");
  const auto killed_at =
      nmpc_line == std::string::npos ? nmpc_line : log.find("killed by signal 9", nmpc_line);
  ASSERT_NE(killed_at, std::string::npos) << log;
  const auto tracking_before = log.rfind("controller: tracking", killed_at);
  ASSERT_NE(tracking_before, std::string::npos) << log;
  const auto settling = log.find("controller: settling", tracking_before);
  ASSERT_NE(settling, std::string::npos) << log;
  EXPECT_NE(log.find("controller: tracking", settling), std::string::npos) << "tracking did not resume\n"
                                                                           << log;
  EXPECT_EQ(log.find("controller: safe-stance", tracking_before), std::string::npos) << log;
}

TEST(ClosedLoop, WbcSettlesOnTheForceFallbackWhenEverySettleQpFails) {
  // The same kill, with every QP of the settle reported failed (--inject-qp-failure settling). Until session
  // 18 five failures in a row handed the moving robot to the stand controller mid-stride, which rolled it
  // over after a 4.1 s NMPC stop (issue #19 point 5). Now the settle goes on under the force fallback (the
  // settle's forces through the legs' Jacobian transpose: force_fallback.hpp) until every foot is down and
  // the trunk has braked, and only then hands the standing robot to the stand controller. With the fallback's
  // stance term of the wrong sign this run falls (checked when the test was written).
  StackRun run;
  const std::string cmd = RunArgs("fallback", "trot_blocks.yaml", "trot_forward.yaml", 18.0, 3, &run) +
                          " --kill nmpc@9 --var wbc_inject_qp_failure=settling";
  const auto r = RunShell(cmd);
  run.output = r.output;
  run.exit_code = r.exit_code;
  const std::string json = ReadFile(run.summary);
  ExpectStable(run, json);
  const std::string log = ReadFile(run.out + "/stack.log");
  const auto settling = log.find("controller: settling");
  ASSERT_NE(settling, std::string::npos) << log;
  const auto safe_stance = log.find("controller: safe-stance", settling);
  ASSERT_NE(safe_stance, std::string::npos) << "the failing settle must end in the safe stance\n" << log;
  EXPECT_NE(log.find("controller: tracking", safe_stance), std::string::npos) << "tracking did not resume\n"
                                                                              << log;
  // The WBC's exit line: at least the settle's 3 τ = 0.6 s on the fallback (500 Hz), every failure answered.
  unsigned long long failures = 0, settles = 0, fallback = 0, safe = 0;
  const auto line = log.find(" QP failures, ");
  ASSERT_NE(line, std::string::npos) << log;
  const auto start = log.rfind("locomanip-wbc: ", line);
  ASSERT_EQ(
      std::sscanf(log.c_str() + start,
                  "locomanip-wbc: %llu QP failures, %llu settle entries, %llu force-fallback cycles, %llu",
                  &failures, &settles, &fallback, &safe),
      4)
      << log.substr(start, 200);
  EXPECT_EQ(settles, 1u);
  EXPECT_EQ(safe, 1u);
  EXPECT_GE(fallback, 300u);
  EXPECT_EQ(fallback, failures);
}

}  // namespace
}  // namespace locomanip::test
