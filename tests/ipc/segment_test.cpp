#include "ipc/segment.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <thread>

#include "ipc/latest_channel.hpp"
#include "test_messages.hpp"
#include "test_stack.hpp"

namespace locomanip::test {
namespace {

TEST(Segment, AttachWithAnotherLayoutIsRefusedWithBothLayoutsNamed) {
  TestStack stack;
  ipc::LatestWriter<PatternMsg> writer(stack.name(), "state");
  try {
    ipc::LatestReader<PatternMsgV2> reader(stack.name(), "state");
    FAIL() << "attach with a mismatched layout must throw";
  } catch (const ipc::Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("refusing to attach"), std::string::npos) << what;
    EXPECT_NE(what.find("/locomanip." + stack.name() + ".state"), std::string::npos) << what;
    EXPECT_NE(what.find("message layout mismatch"), std::string::npos) << what;
    EXPECT_NE(what.find("expected test.PatternMsg 0x"), std::string::npos) << what;
  }
}

TEST(Segment, SecondLiveWriterProcessIsRefusedWithItsPid) {
  TestStack stack;
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  pid_t child = fork();
  if (child == 0) {
    ipc::LatestWriter<PatternMsg> writer(stack.name(), "state");
    char c = 1;
    (void)!write(ready[1], &c, 1);
    pause();
    _exit(0);
  }
  char c;
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  try {
    ipc::LatestWriter<PatternMsg> second(stack.name(), "state");
    ADD_FAILURE() << "a second live writer must be refused";
  } catch (const ipc::Error& e) {
    EXPECT_NE(std::string(e.what()).find("pid " + std::to_string(child)), std::string::npos) << e.what();
  }
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  // The holder is dead: the claim is taken over (the restart path).
  EXPECT_NO_THROW(ipc::LatestWriter<PatternMsg>(stack.name(), "state"));
}

TEST(Segment, ASecondWriterInTheSameProcessIsRefused) {
  TestStack stack;
  ipc::LatestWriter<PatternMsg> writer(stack.name(), "state");
  try {
    ipc::LatestWriter<PatternMsg> second(stack.name(), "state");
    ADD_FAILURE() << "a second writer object of one channel must be refused, in this process too";
  } catch (const ipc::Error& e) {
    EXPECT_NE(std::string(e.what()).find("already has a writer in this process"), std::string::npos)
        << e.what();
  }
}

// Identity is (pid, start time): a live process whose start time is not the recorded writer's is another
// process that got the dead writer's pid. Simulated by rewriting the recorded start time of a live, paused
// writer.
TEST(Segment, AReusedPidDoesNotMakeADeadWriterLookAlive) {
  TestStack stack;
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  pid_t child = fork();
  if (child == 0) {
    ipc::LatestWriter<PatternMsg> writer(stack.name(), "state");
    char c = 1;
    (void)!write(ready[1], &c, 1);
    pause();
    _exit(0);
  }
  char c;
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  const uint64_t started = ipc::ProcessStartTime(child);
  ASSERT_NE(started, 0u);
  EXPECT_NE(ipc::SelfStartTime(), 0u);
  EXPECT_TRUE(ipc::ProcessRunning(child, started));
  EXPECT_FALSE(ipc::ProcessRunning(child, started + 1));
  ipc::LatestReader<PatternMsg> reader(stack.name(), "state");
  EXPECT_EQ(reader.header()->writer_start_time.load(), started)
      << "the claim records the writer's start time";
  EXPECT_THROW(ipc::LatestWriter<PatternMsg>(stack.name(), "state"), ipc::Error)
      << "the real writer is alive";
  reader.header()->writer_start_time.store(started + 1);  // as if `child` were a later process with that pid
  EXPECT_NO_THROW(ipc::LatestWriter<PatternMsg>(stack.name(), "state")) << "a reused pid is not the writer";
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
}

// A child forked without exec (a test's writer, a helper thread's fork) must report its own start time, not
// the parent's it inherited in the cache: else its channel claims name the parent.
TEST(Segment, AForkedChildReportsItsOwnStartTimeNotItsParents) {
  const uint64_t parent = ipc::SelfStartTime();  // fills the cache in the parent
  ASSERT_NE(parent, 0u);
  // Start times are in clock ticks (10 ms): a child forked in the parent's own tick would share its value.
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  pid_t child = fork();
  if (child == 0) {
    const uint64_t self = ipc::SelfStartTime();
    _exit(self == ipc::ProcessStartTime(getpid()) && self != parent ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the child reported its parent's start time";
  EXPECT_EQ(ipc::SelfStartTime(), parent) << "the parent's own value is unchanged";
}

TEST(Segment, AZombieIsNotRunning) {
  pid_t child = fork();
  if (child == 0) _exit(0);
  for (int i = 0; i < 200 && ipc::ProcessRunning(child); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_TRUE(ipc::ProcessAlive(child)) << "not reaped yet: kill(pid, 0) still succeeds";
  EXPECT_FALSE(ipc::ProcessRunning(child));
  waitpid(child, nullptr, 0);
}

TEST(Segment, StaleSegmentsOfADeadStackAreReclaimedAndLiveOnesKept) {
  TestStack stack;
  pid_t child = fork();
  if (child == 0) {
    ipc::LatestWriter<PatternMsg> writer(stack.name(), "crashed");
    _exit(0);  // exits without cleanup, like a crash: the segment stays behind
  }
  waitpid(child, nullptr, 0);
  ipc::LatestWriter<PatternMsg> live(stack.name(), "live");
  auto before = ipc::ListChannels(stack.name());
  EXPECT_EQ(before.size(), 2u);
  EXPECT_EQ(ipc::ReclaimStaleSegments(stack.name()), 1);
  auto after = ipc::ListChannels(stack.name());
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(after[0], "live");
}

TEST(Segment, UnlinkStackLeavesNoSegmentBehind) {
  TestStack stack;
  {
    ipc::LatestWriter<PatternMsg> a(stack.name(), "a");
    ipc::LatestWriter<PatternMsg> b(stack.name(), "b");
  }
  EXPECT_EQ(ipc::UnlinkStack(stack.name()), 2);
  EXPECT_TRUE(ipc::ListChannels(stack.name()).empty());
}

}  // namespace
}  // namespace locomanip::test
