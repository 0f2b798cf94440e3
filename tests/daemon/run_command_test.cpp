// `locomanip run`, the one-shot main job, end to end on real processes: brings the stack up, arms it, runs
// for the duration on the lockstep clock, writes the summary, stops cleanly (no segment left) and exits 0; a
// run during which a critical process dies exits non-zero and names the fault. Also the real-time set-up
// policy: a setting that cannot be applied is fatal with --rt-strict and a warning without.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>

#include <cstdio>
#include <fstream>

#include "read_file.hpp"
#include "stack_harness.hpp"

namespace locomanip::test {
namespace {

// On the lockstep clock the run itself depends on no timing; the supervisor's wall-clock verdicts are set to
// bound only a real hang (hang: 60 s without progress, eviction from the clock: 60 s), so that a worker
// slowed down by a loaded machine is neither killed nor evicted and the summary's final mode and "faulted" do
// not depend on the load.
TEST(RunCommand, LockstepRunArmsRunsForTheDurationAndWritesTheSummary) {
  StackHarness h(R"(stack: {stack}
mode: simulation
clock: lockstep
supervisor: {startup_timeout_s: 60, auto_arm: false, hang_timeout_s: 60, evict_after_s: 60}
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
  // The hang check is out of the way (10 s): it is not what this test is about, and on a slow machine (under
  // ThreadSanitizer) it tripped before the exit it raced with, naming "hung" instead of the exit status.
  StackHarness h(R"(stack: {stack}
mode: simulation
supervisor: {startup_timeout_s: 10, auto_arm: true, hang_timeout_s: 10}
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

// --kill PROCESS@SECONDS: the named process gets a SIGKILL once, at that simulated time; the supervisor
// restarts it (a non-critical process) and the summary lists the kill. A malformed value is an error before
// anything runs.
TEST(RunCommand, KillSendsASigkillAtTheGivenTimeAndTheSummaryListsIt) {
  StackHarness h(R"(stack: {stack}
mode: simulation
clock: lockstep
supervisor: {startup_timeout_s: 60, auto_arm: false, hang_timeout_s: 60, evict_after_s: 0.5}
processes:
  - name: clock
    executable: {bin}/locomanip-clock
    rate_hz: 1000
    clock_master: true
  - name: worker
    executable: {test_bin}/fake_process
    rate_hz: 500
    critical: false
    restart: {policy: always, backoff_s: 0.05}
)");
  const std::string out = "/tmp/locomanip_run_kill_" + h.stack();
  auto r = RunShell(BinDir() + "/locomanip run --config " + h.config() +
                    " --duration 20 --kill worker@1 --out " + out + " --summary-json " + out + "/s.json");
  EXPECT_EQ(r.exit_code, 0) << r.output << ReadFile(out + "/stack.log");
  EXPECT_NE(r.output.find("--kill: SIGKILL to worker (pid "), std::string::npos) << r.output;
  const std::string json = ReadFile(out + "/s.json");
  EXPECT_NE(json.find("\"kills\":[{\"process\":\"worker\",\"at_s\":1,\"sent\":true,\"sent_at_s\":"),
            std::string::npos)
      << json;
  EXPECT_NE(json.find("\"worker\":{\"restarts\":1"), std::string::npos) << json;
  EXPECT_NE(ReadFile(out + "/stack.log").find("killed by signal 9"), std::string::npos);

  for (const char* bad : {"worker", "@1", "worker@", "worker@-1", "worker@soon"}) {
    auto e = RunShell(BinDir() + "/locomanip run --config " + h.config() + " --duration 1 --kill " + bad +
                      " --out " + out);
    EXPECT_EQ(e.exit_code, 2) << bad << ": " << e.output;
    EXPECT_NE(e.output.find("expected PROCESS@SECONDS"), std::string::npos) << bad << ": " << e.output;
  }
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

// `health --watch` redraws the screen every interval until SIGINT. How many frames a fixed wall time holds
// depends on the load, so the watch is interrupted once it has drawn three (a hang bound of 60 s), and must
// then end.
TEST(HealthCli, WatchRefreshesUntilInterrupted) {
  StackHarness h(R"(stack: {stack}
mode: simulation
supervisor: {startup_timeout_s: 30, hang_timeout_s: 10.0}
processes:
  - name: only
    executable: {test_bin}/fake_process
    rate_hz: 100
)");
  h.Start();
  ASSERT_TRUE(
      h.WaitFor([](const auto& s) { return s.running && s.status.mode == ipc::SafetyMode::kStandby; }, 60));
  const std::string out = "/tmp/locomanip_watch_" + h.stack() + ".txt";
  const std::string cmd = "exec " + h.Cli("health --watch --interval 0.2") + " > " + out + " 2>&1";
  const pid_t watch = fork();
  ASSERT_GE(watch, 0);
  if (watch == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  auto frames_in = [](const std::string& text) {
    size_t frames = 0;
    for (size_t at = 0; (at = text.find("\033[H\033[2J", at)) != std::string::npos; ++at) ++frames;
    return frames;
  };
  std::string text;
  for (const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
       frames_in(text = ReadFile(out)) < 3 && std::chrono::steady_clock::now() < give_up;)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  kill(watch, SIGINT);
  int status = 0;
  bool ended = false;
  for (const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
       !(ended = waitpid(watch, &status, WNOHANG) == watch) && std::chrono::steady_clock::now() < give_up;)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (!ended) {
    kill(watch, SIGKILL);
    waitpid(watch, nullptr, 0);
  }
  text = ReadFile(out);
  std::remove(out.c_str());
  EXPECT_GE(frames_in(text), 3u) << text;
  EXPECT_TRUE(ended) << "the watch did not end on SIGINT";
  EXPECT_NE(text.find("only"), std::string::npos);
}

}  // namespace
}  // namespace locomanip::test
