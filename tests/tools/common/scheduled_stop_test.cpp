// `locomanip run --stop` and `bench terrain --stop` (tools/common/scheduled_stop.hpp): the parse, the
// per-seed spread of times and durations, and the signals on a real child process (its stop and continue seen
// by waitpid).
#include "tools/common/scheduled_stop.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace locomanip::tools {
namespace {

TEST(StopSpec, ParsesTimesAndDurationsFixedOrAsRanges) {
  const StopSpec fixed = ParseStopSpec("nmpc@9.5/2");
  EXPECT_EQ(fixed.when.process, "nmpc");
  EXPECT_EQ(KillTime(fixed.when, 3), 9.5);
  EXPECT_EQ(StopDuration(fixed, 3), 2.0);
  const StopSpec ranges = ParseStopSpec("nmpc@6:20/0.1:5");
  EXPECT_EQ(ranges.when.t0, 6.0);
  EXPECT_EQ(ranges.when.t1, 20.0);
  EXPECT_EQ(ranges.d0, 0.1);
  EXPECT_EQ(ranges.d1, 5.0);
  for (const char* bad : {"nmpc@9.5", "nmpc@9.5/", "nmpc@9.5/0", "nmpc@9.5/-1", "nmpc@9.5/x", "@3/1",
                          "nmpc@6:2/1", "nmpc@6:20/5:1", "nmpc@6:20/1:1", "nmpc@6:20/0:1", "nmpc/1"})
    EXPECT_THROW(ParseStopSpec(bad), std::invalid_argument) << bad;
}

TEST(StopSpec, TwentySeedsCoverEveryDecadeOfTheDurationsInsideTheRange) {
  const StopSpec s = ParseStopSpec("nmpc@6:20/0.1:5");
  // log10 of [0.1, 5) spans 1.7 decades: four slices of 0.425 decades, each hit by two or more seeds.
  std::vector<int> slices(4, 0);
  for (int64_t seed = 0; seed < 20; ++seed) {
    const double d = StopDuration(s, seed);
    ASSERT_GE(d, 0.1);
    ASSERT_LT(d, 5.0);
    ++slices[static_cast<std::size_t>(std::log10(d / 0.1) / (std::log10(50.0) / 4))];
  }
  for (int n : slices) EXPECT_GE(n, 2);
  EXPECT_EQ(StopDuration(s, 7), StopDuration(s, 7)) << "deterministic";
}

TEST(ScheduledStop, TheRunsFormHasOneTimeAndOneDuration) {
  const ScheduledStop s = ParseScheduledStop("nmpc@9.5/2");
  EXPECT_EQ(s.process, "nmpc");
  EXPECT_EQ(s.at_s, 9.5);
  EXPECT_EQ(s.for_s, 2.0);
  for (const char* bad : {"nmpc@6:20/1", "nmpc@6/1:2", "nmpc@6", "nmpc"})
    EXPECT_THROW(ParseScheduledStop(bad), std::invalid_argument) << bad;
}

// A child that sleeps until killed, shown to the functions as the supervised process "nmpc".
struct SleepingChild {
  pid_t pid = ::fork();
  SleepingChild() {
    if (pid == 0) {
      for (;;) ::pause();
    }
  }
  ~SleepingChild() {
    ::kill(pid, SIGKILL);
    ::kill(pid, SIGCONT);
    int status;
    ::waitpid(pid, &status, 0);
  }
  StackSnapshot Snapshot(pid_t shown_pid) const {
    StackSnapshot s;
    ProcessSnapshot p;
    std::strncpy(p.supervised.name, "nmpc", sizeof(p.supervised.name) - 1);
    p.supervised.pid = shown_pid;
    p.supervised.state = ipc::SupervisedState::kRunning;
    s.processes.push_back(p);
    return s;
  }
  // What waitpid reports next: 's' stopped, 'c' continued, '-' nothing within 2 s.
  char NextChange() const {
    for (int i = 0; i < 200; ++i) {
      int status = 0;
      if (::waitpid(pid, &status, WNOHANG | WUNTRACED | WCONTINUED) == pid) {
        if (WIFSTOPPED(status)) return 's';
        if (WIFCONTINUED(status)) return 'c';
        return '?';
      }
      ::usleep(10'000);
    }
    return '-';
  }
};

TEST(ScheduledStop, StopsWhenDueAndContinuesAfterItsDuration) {
  SleepingChild child;
  ASSERT_GT(child.pid, 0);
  ScheduledStop s = ParseScheduledStop("nmpc@2/0.5");
  const StackSnapshot snap = child.Snapshot(child.pid);
  EXPECT_FALSE(StopIfDue(s, 1.9, snap));
  EXPECT_FALSE(ResumeIfDue(s, 1.9, snap)) << "nothing to resume before the stop";
  ASSERT_TRUE(StopIfDue(s, 2.001, snap));
  EXPECT_EQ(s.pid, child.pid);
  EXPECT_EQ(child.NextChange(), 's');
  EXPECT_FALSE(StopIfDue(s, 2.2, snap)) << "once";
  EXPECT_FALSE(ResumeIfDue(s, 2.4, snap)) << "0.5 s after 2.001 s is not yet";
  EXPECT_EQ(child.NextChange(), '-');
  ASSERT_TRUE(ResumeIfDue(s, 2.502, snap));
  EXPECT_EQ(s.resumed_at_s, 2.502);
  EXPECT_EQ(child.NextChange(), 'c');
  EXPECT_FALSE(ResumeIfDue(s, 3.0, snap, /*force=*/true)) << "once";
}

TEST(ScheduledStop, AForcedResumeAtTheEndContinuesAProcessStillStopped) {
  SleepingChild child;
  ScheduledStop s = ParseScheduledStop("nmpc@0/100");
  const StackSnapshot snap = child.Snapshot(child.pid);
  ASSERT_TRUE(StopIfDue(s, 0.0, snap));
  EXPECT_EQ(child.NextChange(), 's');
  EXPECT_FALSE(ResumeIfDue(s, 1.0, snap));
  EXPECT_TRUE(ResumeIfDue(s, 1.0, snap, /*force=*/true));
  EXPECT_EQ(child.NextChange(), 'c');
}

TEST(ScheduledStop, AProcessTheSupervisorReplacedIsNotSignalled) {
  SleepingChild child;
  ScheduledStop s = ParseScheduledStop("nmpc@0/0.1");
  ASSERT_TRUE(StopIfDue(s, 0.0, child.Snapshot(child.pid)));
  EXPECT_EQ(child.NextChange(), 's');
  // The hang check killed the stopped pid and started another: its pid is not ours to signal any more.
  EXPECT_FALSE(ResumeIfDue(s, 1.0, child.Snapshot(child.pid + 100000)));
  EXPECT_TRUE(s.resumed);
  EXPECT_EQ(s.resumed_at_s, -1);
  EXPECT_EQ(child.NextChange(), '-') << "still stopped: the signal went nowhere";
}

TEST(ScheduledStop, ANotRunningProcessIsNotStopped) {
  SleepingChild child;
  ScheduledStop s = ParseScheduledStop("nmpc@0/1");
  StackSnapshot snap = child.Snapshot(child.pid);
  snap.processes[0].supervised.state = ipc::SupervisedState::kStarting;
  EXPECT_FALSE(StopIfDue(s, 5.0, snap));
  EXPECT_FALSE(s.sent);
  EXPECT_EQ(child.NextChange(), '-');
}

}  // namespace
}  // namespace locomanip::tools
