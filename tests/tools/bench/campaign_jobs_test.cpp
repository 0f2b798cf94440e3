// The job loop both campaign programs share (tools/bench/campaign_jobs.hpp) on real child processes (sh,
// sleep) and a scripted JobSource: parallelism, one DDS domain per running child, waiting for a domain, a
// run that cannot be prepared, the wall limit, SIGINT-style stops and a verdict that stops the campaign.
// The locks live in a private folder, so no campaign or parallel test holds these domains.
#include "tools/bench/campaign_jobs.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <set>
#include <string>

namespace locomanip::tools::bench {
namespace {

namespace fs = std::filesystem;

// Runs `commands[k]` (sh -c) as job k, in order; what Finish saw is kept for the test.
class ScriptedJobs : public JobSource {
 public:
  ScriptedJobs(std::string dir, std::vector<std::string> commands)
      : dir_(std::move(dir)), commands_(std::move(commands)) {}

  std::optional<std::size_t> Peek() override {
    if (next_ >= commands_.size()) return std::nullopt;
    return next_;
  }
  std::optional<JobLaunch> Prepare(std::size_t key, int domain, std::string* error) override {
    next_ = key + 1;
    if (fail_prepare.count(key)) {
      *error = "cannot prepare " + std::to_string(key);
      return std::nullopt;
    }
    if (domain >= 0) {
      EXPECT_EQ(running_domains.count(domain), 0u) << "domain " << domain << " handed out twice";
      running_domains.insert(domain);
    }
    domains[key] = domain;
    ++running;
    max_running = std::max(max_running, running);
    JobLaunch l;
    l.run_dir_abs = dir_ + "/job" + std::to_string(key);
    ResetDirectory(l.run_dir_abs);
    l.argv = {"/bin/sh", "-c", commands_[key]};
    l.stack = "ctest_jobs_" + std::to_string(::getpid()) + "_" + std::to_string(key);
    l.timeout_s = timeout_s;
    return l;
  }
  JobVerdict Finish(const FinishedJob& job) override {
    --running;
    running_domains.erase(domains[job.key]);
    finished.push_back(job);
    JobVerdict v;
    v.outcome = job.exit_code == 0   ? JobOutcome::kGood
                : job.exit_code == 1 ? JobOutcome::kBad
                                     : JobOutcome::kError;
    v.event = "job " + std::to_string(job.key) + " exited " + std::to_string(job.exit_code);
    if (stop_after_first) v.stop = "stop requested by the verdict";
    return v;
  }

  std::set<std::size_t> fail_prepare;
  bool stop_after_first = false;
  double timeout_s = 60;
  std::map<std::size_t, int> domains;
  std::set<int> running_domains;
  int running = 0, max_running = 0;
  std::vector<FinishedJob> finished;

 private:
  std::string dir_;
  std::vector<std::string> commands_;
  std::size_t next_ = 0;
};

class JobLoopTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() / ("locomanip_job_loop_" + std::to_string(::getpid()))).string();
    ResetDirectory(dir_);
    ResetDirectory(dir_ + "/locks");
    options_.program = "test";
    options_.lock_dir = dir_ + "/locks";
    options_.domain_first = 10;
    options_.domain_last = 20;
    options_.poll_s = 0.02;
    options_.interrupt_message = "interrupted";
    options_.domain_wait_message = "no free domain";
    options_.stop_requested = [] { return false; };
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string dir_;
  JobLoopOptions options_;
  ProgressPrinter progress_;
};

TEST_F(JobLoopTest, RunsEveryJobAtMostNAtOnceEachOnADomainOfItsOwnAndCountsTheVerdicts) {
  ScriptedJobs jobs(dir_,
                    {"sleep 0.2; exit 0", "sleep 0.2; exit 1", "exit 0", "exit 5", "sleep 0.1; exit 0"});
  options_.jobs = 2;
  const JobLoopResult r = RunJobs(jobs, options_, progress_);
  EXPECT_FALSE(r.interrupted);
  EXPECT_EQ(r.finished, 5u);
  EXPECT_EQ(r.good, 3u);
  EXPECT_EQ(r.bad, 1u);
  EXPECT_EQ(r.errors, 1u);
  EXPECT_EQ(jobs.max_running, 2);
  for (const auto& [key, domain] : jobs.domains) {
    EXPECT_GE(domain, 10) << key;
    EXPECT_LT(domain, 20) << key;
  }
  for (const FinishedJob& f : jobs.finished) {
    EXPECT_FALSE(f.interrupted);
    EXPECT_FALSE(f.timed_out);
    EXPECT_EQ(f.run_dir_abs, dir_ + "/job" + std::to_string(f.key));
    EXPECT_EQ(StoppedJobError(f, "episode"), "");
  }
  // Every domain is free again.
  int fd = -1;
  EXPECT_EQ(AcquireDomain(10, 11, options_.lock_dir, &fd), 10);
  ::close(fd);
}

TEST_F(JobLoopTest, WithoutDomainLocksTheRunsGetNone) {
  ScriptedJobs jobs(dir_, {"exit 0"});
  options_.lock_domains = false;
  EXPECT_EQ(RunJobs(jobs, options_, progress_).good, 1u);
  EXPECT_EQ(jobs.domains.at(0), -1);
}

TEST_F(JobLoopTest, WithNoFreeDomainItWaitsAndSaysSoOnce) {
  int held = -1;
  ASSERT_EQ(AcquireDomain(10, 11, options_.lock_dir, &held), 10);
  options_.domain_last = 11;
  ScriptedJobs jobs(dir_, {"exit 0"});
  int polls = 0;
  options_.stop_requested = [&] {
    if (++polls == 20) ::close(held);  // another holder lets go: the job runs
    return false;
  };
  testing::internal::CaptureStderr();
  const JobLoopResult r = RunJobs(jobs, options_, progress_);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(r.good, 1u);
  EXPECT_GE(polls, 20);
  EXPECT_EQ(jobs.domains.at(0), 10);
  ASSERT_NE(err.find("no free domain"), std::string::npos) << err;
  EXPECT_EQ(err.find("no free domain"), err.rfind("no free domain")) << "said once: " << err;
}

TEST_F(JobLoopTest, ARunThatCannotBePreparedIsSaidAndItsDomainGoesToTheNext) {
  options_.domain_last = 11;  // one domain: the second job gets it only if the first gave it back
  ScriptedJobs jobs(dir_, {"exit 0", "exit 0"});
  jobs.fail_prepare = {0};
  testing::internal::CaptureStderr();
  const JobLoopResult r = RunJobs(jobs, options_, progress_);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(r.finished, 1u);
  EXPECT_EQ(jobs.domains.at(1), 10);
  EXPECT_NE(err.find("cannot prepare 0"), std::string::npos) << err;
}

TEST_F(JobLoopTest, TheWallLimitKillsARunAndNamesIt) {
  ScriptedJobs jobs(dir_, {"exec sleep 30"});
  jobs.timeout_s = 0.2;
  const JobLoopResult r = RunJobs(jobs, options_, progress_);
  ASSERT_EQ(jobs.finished.size(), 1u);
  EXPECT_TRUE(jobs.finished[0].timed_out);
  EXPECT_EQ(r.errors, 1u);
  EXPECT_EQ(StoppedJobError(jobs.finished[0], "trial"), "killed after the trial timeout of 0 s (wall)");
}

TEST_F(JobLoopTest, AStopTerminatesTheRunningChildrenWhichAreInterruptedNotResults) {
  ScriptedJobs jobs(dir_, {"exec sleep 30", "exec sleep 30", "exit 0"});
  options_.jobs = 2;
  int polls = 0;
  options_.stop_requested = [&] { return ++polls > 3; };
  const JobLoopResult r = RunJobs(jobs, options_, progress_);
  EXPECT_TRUE(r.interrupted);
  ASSERT_EQ(jobs.finished.size(), 2u) << "the third job never started";
  for (const FinishedJob& f : jobs.finished) {
    EXPECT_TRUE(f.interrupted);
    EXPECT_FALSE(f.timed_out);
    EXPECT_EQ(f.exit_code, 128 + SIGTERM);
    EXPECT_EQ(StoppedJobError(f, "episode"), "interrupted");
  }
}

TEST_F(JobLoopTest, AVerdictThatStopsTheCampaignLaunchesNothingMore) {
  ScriptedJobs jobs(dir_, {"exit 0", "exit 0", "exit 0"});
  jobs.stop_after_first = true;
  testing::internal::CaptureStderr();
  const JobLoopResult r = RunJobs(jobs, options_, progress_);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(r.finished, 1u);
  EXPECT_LT(err.find("stop requested by the verdict"), err.find("job 0 exited 0"))
      << "the reason first: " << err;
}

}  // namespace
}  // namespace locomanip::tools::bench
