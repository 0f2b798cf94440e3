// ChildRun, the child-process handling both campaign programs share (tools/bench/campaign_process.hpp), on
// real child processes (sh, sleep): exit codes, the wall limit, an interrupt, a failed exec, the command and
// log files, and the DDS domain lock released when the child is reaped.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include "tools/bench/campaign_process.hpp"

namespace locomanip::tools::bench {
namespace {

namespace fs = std::filesystem;

class ChildRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("locomanip_child_run_" + std::to_string(::getpid()));
    ResetDirectory(dir_.string());
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Polls until the child has exited (at most `limit_s` of wall time); the exit code, or -2 if still running.
  static int Reap(ChildRun& c, double timeout_s, double limit_s) {
    const double t0 = NowS();
    int rc = -1;
    while (NowS() - t0 < limit_s) {
      if (c.Poll(timeout_s, &rc)) return rc;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return -2;
  }
  std::string Run(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

TEST_F(ChildRunTest, ExitCodeCommandAndLogAreRecorded) {
  ChildRun c;
  const std::string run = Run("ok");
  ResetDirectory(run);
  ASSERT_TRUE(c.Start({"/bin/sh", "-c", "sleep 0.2; echo hello; exit 3"}, run, "ctest_child_ok", -1, -1));
  EXPECT_EQ(Reap(c, 30, 30), 3);
  EXPECT_FALSE(c.timed_out());
  EXPECT_EQ(ReadFile(run + "/command.txt"), "/bin/sh -c sleep 0.2; echo hello; exit 3\n");
  EXPECT_EQ(ReadFile(run + "/run.log"), "hello\n");
  // The child slept 0.2 s before exiting: its wall time is at least that (a lower bound, whatever the load).
  EXPECT_GE(c.wall_s(), 0.2);
}

TEST_F(ChildRunTest, MissingProgramExits127) {
  ChildRun c;
  const std::string run = Run("missing");
  ResetDirectory(run);
  ASSERT_TRUE(c.Start({"/nonexistent/locomanip"}, run, "ctest_child_missing", -1, -1));
  EXPECT_EQ(Reap(c, 30, 30), 127);
}

TEST_F(ChildRunTest, WallLimitTerminatesTheChild) {
  ChildRun c;
  const std::string run = Run("slow");
  ResetDirectory(run);
  ASSERT_TRUE(c.Start({"/bin/sleep", "30"}, run, "ctest_child_slow", -1, -1));
  EXPECT_EQ(Reap(c, /*timeout_s=*/0.2, /*limit_s=*/20), 128 + SIGTERM);
  EXPECT_TRUE(c.timed_out());
}

TEST_F(ChildRunTest, TerminateIsAnInterruptNotATimeout) {
  ChildRun c;
  const std::string run = Run("interrupted");
  ResetDirectory(run);
  ASSERT_TRUE(c.Start({"/bin/sleep", "30"}, run, "ctest_child_int", -1, -1));
  int rc = -1;
  EXPECT_FALSE(c.Poll(600, &rc));  // still running
  c.Terminate();
  EXPECT_EQ(Reap(c, 600, 20), 128 + SIGTERM);
  EXPECT_FALSE(c.timed_out());
}

TEST_F(ChildRunTest, TheDomainLockIsHeldWhileTheChildRunsAndReleasedWhenItIsReaped) {
  // Domain 199 in a private lock folder: no other test or campaign can hold it.
  const std::string locks = Run("locks");
  ResetDirectory(locks);
  int fd = -1;
  const int domain = AcquireDomain(199, 200, locks, &fd);
  ASSERT_EQ(domain, 199);
  ChildRun c;
  const std::string run = Run("locked");
  ResetDirectory(run);
  ASSERT_TRUE(c.Start({"/bin/sleep", "0.3"}, run, "ctest_child_lock", domain, fd));
  EXPECT_EQ(c.domain(), 199);
  int other = -1;
  EXPECT_EQ(AcquireDomain(199, 200, locks, &other), -1) << "the running child's domain must stay locked";
  EXPECT_EQ(Reap(c, 30, 30), 0);
  EXPECT_EQ(AcquireDomain(199, 200, locks, &other), 199) << "a reaped child's domain is free again";
  ::close(other);
}

TEST(CampaignStatusLine, CountsWordsAndTheEtaFromTheRunsSoFar) {
  // 4 of 10 done in 120 s: 30 s each, 6 left → 180 s = 3.0 min.
  EXPECT_EQ(CampaignStatusLine({4, 10, 3, 1, 0, 2, false, "ok", "failed"}, 120.0),
            "[4/10] 3 ok, 1 failed, 0 errors | 2 running | 2.0 min elapsed, ETA 3.0 min");
  EXPECT_EQ(CampaignStatusLine({0, 48, 0, 0, 0, 1, true, "pass", "fail"}, 5.0),
            "[0/~48] 0 pass, 0 fail, 0 errors | 1 running | 5 s elapsed, ETA ?");
  // More finished than planned (a bisection's estimate was low): no negative ETA.
  EXPECT_EQ(CampaignStatusLine({50, 48, 25, 25, 0, 0, true, "pass", "fail"}, 100.0),
            "[50/~48] 25 pass, 25 fail, 0 errors | 0 running | 100 s elapsed, ETA 0 s");
}

}  // namespace
}  // namespace locomanip::tools::bench
