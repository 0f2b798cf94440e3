// `locomanip run`, the one-shot main job, end to end on real processes: brings the stack up, arms it, runs
// for the duration on the lockstep clock, writes the summary, stops cleanly (no segment left) and exits 0; a
// run during which a critical process dies exits non-zero and names the fault. Also the real-time set-up
// policy: a setting that cannot be applied is fatal with --rt-strict and a warning without.
#include <gtest/gtest.h>

#include <fstream>

#include "read_file.hpp"
#include "stack_harness.hpp"

namespace locomanip::test {
namespace {


TEST(RunCommand, LockstepRunArmsRunsForTheDurationAndWritesTheSummary) {
  StackHarness h(R"(stack: {stack}
mode: simulation
clock: lockstep
supervisor: {startup_timeout_s: 10, auto_arm: false}
processes:
  - name: clock
    executable: {bin}/locomanip-clock
    rate_hz: 1000
    clock_master: true
  - name: worker
    executable: {test_bin}/fake_process
    rate_hz: 500
)");
  const std::string out = "/tmp/locomanip_run_" + h.stack();
  auto r = RunShell(BinDir() + "/locomanip run --config " + h.config() + " --duration 2 --out " + out +
                    " --summary-json " + out + "/s.json");
  EXPECT_EQ(r.exit_code, 0) << r.output << ReadFile(out + "/stack.log");
  const std::string json = ReadFile(out + "/s.json");
  EXPECT_TRUE(json.find("\"final_mode\":\"RUNNING\"") != std::string::npos ||
              json.find("\"final_mode\":\"ARMED\"") != std::string::npos)
      << json;
  EXPECT_NE(json.find("\"ran_s\":2,"), std::string::npos) << "exactly the requested simulated time: " << json;
  for (const char* key : {"\"clock\":\"lockstep\"", "\"faulted\":false", "\"worker\":{",
                          "\"cycle_p99_ms\":", "\"deadline_misses\":0"})
    EXPECT_NE(json.find(key), std::string::npos) << key << " missing in " << json;
  EXPECT_NE(r.output.find("summary (lockstep clock): ran 2."), std::string::npos) << r.output;
  for (const std::string& file : {out + "/s.json", out + "/summary.json"})
    EXPECT_EQ(
        RunShell("/usr/bin/python3 -c 'import json, sys; json.load(open(sys.argv[1]))' " + file).exit_code, 0)
        << file << " is not valid JSON: " << ReadFile(file);
  EXPECT_TRUE(ipc::ListChannels(h.stack()).empty()) << "the run left shared-memory segments behind";
}

TEST(RunCommand, RunWhoseCriticalProcessDiesExitsNonZeroAndNamesTheFault) {
  StackHarness h(R"(stack: {stack}
mode: simulation
supervisor: {startup_timeout_s: 10, auto_arm: true}
processes:
  - name: fragile
    executable: {test_bin}/fake_process
    rate_hz: 100
    args: ["--exit-after", "0.3", "--exit-code", "7"]
    restart: {policy: never}
)");
  const std::string out = "/tmp/locomanip_run_" + h.stack();
  auto r = RunShell(BinDir() + "/locomanip run --config " + h.config() + " --duration 1.5 --out " + out);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("FAULT: fragile exited with status 7"), std::string::npos) << r.output;
  EXPECT_NE(ReadFile(out + "/summary.json").find("\"faulted\":true"), std::string::npos);
}

TEST(RunCommand, BadConfigIsAnErrorBeforeAnythingStarts) {
  auto r =
      RunShell(BinDir() + "/locomanip run --config /nonexistent.yaml --duration 1 --out /tmp/locomanip_bad");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("configuration error: /nonexistent.yaml: cannot open"), std::string::npos)
      << r.output;
}

TEST(RealtimeSetup, StrictProcessRefusesToStartNamingTheSettingThatFailed) {
  auto r = RunShell(TestBinDir() + "/fake_process --stack rtstrict" + std::to_string(getpid()) +
                    " --rt-cpus 1000 --rt-strict --exit-after 0.1");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("real-time setting cpus=1000 could not be applied"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("refusing to start"), std::string::npos) << r.output;
  ipc::UnlinkStack("rtstrict" + std::to_string(getpid()));
}

TEST(RealtimeSetup, SimulationProcessWarnsAndRuns) {
  auto r = RunShell(TestBinDir() + "/fake_process --stack rtwarn" + std::to_string(getpid()) +
                    " --rt-cpus 1000 --exit-after 0.1");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("real-time setting cpus=1000 not applied, continuing"), std::string::npos)
      << r.output;
  ipc::UnlinkStack("rtwarn" + std::to_string(getpid()));
}

TEST(HealthCli, WatchRefreshesUntilInterrupted) {
  StackHarness h(R"(stack: {stack}
mode: simulation
supervisor: {startup_timeout_s: 10}
processes:
  - name: only
    executable: {test_bin}/fake_process
    rate_hz: 100
)");
  h.Start();
  ASSERT_TRUE(
      h.WaitFor([](const auto& s) { return s.running && s.status.mode == ipc::SafetyMode::kStandby; }, 15));
  auto r = RunShell("timeout -s INT 1.2 " + h.Cli("health --watch --interval 0.2"));
  size_t frames = 0;
  for (size_t at = 0; (at = r.output.find("\033[H\033[2J", at)) != std::string::npos; ++at) ++frames;
  EXPECT_GE(frames, 3u) << r.output;
  EXPECT_NE(r.output.find("only"), std::string::npos);
}

}  // namespace
}  // namespace locomanip::test
