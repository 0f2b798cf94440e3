// The phase-locked loop of the 500 Hz chain (daemon/runtime/arrival_loop.hpp) on a clock the test drives:
// cycles start at their input's arrival, run without it at the deadline and keep the rhythm, never ask for
// an input before the minimum spacing, count overruns as PeriodicLoop does, and feed the timing record. Then
// its wait on a real shared-memory channel (WaitForArrival) across threads, asserting only what it
// guarantees: a new input, never before `earliest`, never past the deadline without one; and the grid's
// in-cycle wait of a stage's input (ChainInput::WaitOnGrid, daemon/runtime/chain_stage.hpp).
#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <thread>
#include <vector>

#include "../ipc/test_messages.hpp"
#include "../ipc/test_stack.hpp"
#include "daemon/runtime/arrival_loop.hpp"
#include "daemon/runtime/chain_stage.hpp"
#include "daemon/runtime/chain_wait.hpp"
#include "daemon/runtime/timing_record.hpp"
#include "ipc/latest_channel.hpp"
#include "manual_clock.hpp"

namespace locomanip::runtime {
namespace {

using test::ManualClock;

constexpr int64_t kPeriod = 2000;

// A wait that replays scripted input times (−1: none comes), moving the clock as a real wait would: to the
// input, no earlier than `earliest`; or to the deadline.
struct ScriptedWait {
  ManualClock* clock;
  std::vector<int64_t> inputs;
  std::vector<int64_t> earliest_asked, deadline_asked;
  std::size_t next = 0;
  Arrival operator()(int64_t earliest, int64_t deadline) {
    earliest_asked.push_back(earliest);
    deadline_asked.push_back(deadline);
    const int64_t t = next < inputs.size() ? inputs[next++] : -1;
    if (t < 0 || std::max(t, earliest) > deadline) {
      clock->now = std::max(clock->now, deadline);
      return Arrival{false, deadline};
    }
    clock->now = std::max({clock->now, t, earliest});
    return Arrival{true, t};
  }
};

struct Cycle {
  int64_t due, now;
  bool arrived;
  bool operator==(const Cycle&) const = default;
};

std::vector<Cycle> RunCycles(ArrivalLoop& loop, ScriptedWait& wait, std::size_t n,
                             ManualClock* clock = nullptr, uint64_t overrun_index = ~0ull,
                             int64_t overrun_ns = 0) {
  std::vector<Cycle> cycles;
  loop.Run(wait, [&](const CycleInfo& c) {
    cycles.push_back({c.due_ns, c.now_ns, c.input_arrived});
    if (clock && c.index == overrun_index) clock->now += overrun_ns;
    return cycles.size() == n ? CycleAction::kStop : CycleAction::kContinue;
  });
  return cycles;
}

TEST(ArrivalLoop, EachInputStartsACycleAtItsArrivalWhateverItsPhase) {
  ManualClock clock;
  ArrivalLoop loop(clock, ArrivalTiming{kPeriod, 0, 500});
  // A source whose phase is not the grid's (300 ns past it), with one input 400 ns late.
  ScriptedWait wait{&clock, {300, 2300, 4700, 6300}};
  const auto cycles = RunCycles(loop, wait, 4);
  EXPECT_EQ(cycles, (std::vector<Cycle>{
                        {300, 300, true}, {2300, 2300, true}, {4700, 4700, true}, {6300, 6300, true}}));
  EXPECT_EQ(loop.timeouts(), 0u);
  EXPECT_EQ(loop.overruns(), 0u);
  // Each deadline is one period after the last input, plus the grace.
  EXPECT_EQ(wait.deadline_asked, (std::vector<int64_t>{2500, 2800, 4800, 7200}));
}

TEST(ArrivalLoop, WithoutItsInputItRunsAtTheDeadlineAndKeepsTheRhythm) {
  ManualClock clock;
  clock.now = 1000;
  ArrivalLoop loop(clock, ArrivalTiming{kPeriod, 0, 500});
  ScriptedWait wait{&clock, {-1, -1, -1, 8000, -1}};  // the source is silent, comes back once, stops
  const auto cycles = RunCycles(loop, wait, 5);
  EXPECT_EQ(cycles, (std::vector<Cycle>{{3500, 3500, false},
                                        {5500, 5500, false},
                                        {7500, 7500, false},
                                        {8000, 8000, true},
                                        {10500, 10500, false}}));
  EXPECT_EQ(loop.timeouts(), 1u) << "before the first input the stage has not begun: not counted";
}

TEST(ArrivalLoop, AnInputThatReturnsAfterTimeoutsLocksTheLoopToItAgain) {
  ManualClock clock;
  ArrivalLoop loop(clock, ArrivalTiming{kPeriod, 0, 500});
  ScriptedWait wait{&clock, {-1, 3000, 5000}};
  const auto cycles = RunCycles(loop, wait, 3);
  EXPECT_EQ(cycles, (std::vector<Cycle>{{2500, 2500, false}, {3000, 3000, true}, {5000, 5000, true}}));
  EXPECT_EQ(wait.deadline_asked, (std::vector<int64_t>{2500, 4500, 5500}));
}

TEST(ArrivalLoop, NeverAsksForAnInputBeforeTheMinimumSpacing) {
  ManualClock clock;
  ArrivalLoop loop(clock, ArrivalTiming{kPeriod, 1500, 1000});
  // A 1 kHz source: the wait is asked from 1.5 periods' spacing on, so every other input starts a cycle.
  ScriptedWait wait{&clock, {0, 2000, 4000}};
  const auto cycles = RunCycles(loop, wait, 3);
  EXPECT_EQ(wait.earliest_asked, (std::vector<int64_t>{0, 1500, 3500}));
  EXPECT_EQ(cycles, (std::vector<Cycle>{{0, 0, true}, {2000, 2000, true}, {4000, 4000, true}}));
}

TEST(ArrivalLoop, AfterATimeoutTheNextInputStartsACycleWithoutTheSpacing) {
  ManualClock clock;
  ArrivalLoop loop(clock, ArrivalTiming{kPeriod, 1500, 500});
  // The input after the timeout at 2500 comes 100 ns later: with the spacing it would wait until 4000.
  ScriptedWait wait{&clock, {0, -1, 2600, 4600}};
  const auto cycles = RunCycles(loop, wait, 4);
  EXPECT_EQ(wait.earliest_asked, (std::vector<int64_t>{0, 1500, 2500, 4100}));
  EXPECT_EQ(cycles,
            (std::vector<Cycle>{{0, 0, true}, {2500, 2500, false}, {2600, 2600, true}, {4600, 4600, true}}));
  EXPECT_EQ(loop.timeouts(), 1u);
}

TEST(ArrivalLoop, TheExpectedArrivalFollowsTheWakeUpNotTheInputsOwnTime) {
  ManualClock clock;
  ArrivalLoop loop(clock, ArrivalTiming{kPeriod, 0, 500});
  // A DDS source time 300 ns before the wake-up: each deadline is a period and the grace after the wake-up.
  std::vector<int64_t> deadlines;
  loop.Run(
      [&](int64_t, int64_t deadline) {
        deadlines.push_back(deadline);
        clock.now += 2000;
        return Arrival{true, clock.now - 300};
      },
      [&](const CycleInfo& c) { return c.index == 2 ? CycleAction::kStop : CycleAction::kContinue; });
  EXPECT_EQ(deadlines, (std::vector<int64_t>{2500, 4500, 6500}));
}

TEST(ArrivalLoop, AnOverrunIsAMissWithItsSkippedPeriodsAndTheNextDeadlineIsAhead) {
  ManualClock clock;
  ArrivalLoop loop(clock, ArrivalTiming{kPeriod, 0, 500});
  ScriptedWait wait{&clock, {0, 2000, -1, 10000}};
  // The second cycle's body takes 2.6 periods: it ends at 7200, past 4000 and 6000.
  const auto cycles = RunCycles(loop, wait, 4, &clock, 1, 5200);
  EXPECT_EQ(loop.overruns(), 1u);
  EXPECT_EQ(loop.skipped(), 2u);
  ASSERT_EQ(wait.deadline_asked.size(), 4u);
  EXPECT_GT(wait.deadline_asked[2], 7200) << "a deadline already past would start a cycle at once";
  EXPECT_EQ(wait.deadline_asked[2], 8500);
  EXPECT_FALSE(cycles[2].arrived);
}

TEST(ArrivalLoop, AnInputTimeOutsideTheCycleIsClampedToIt) {
  ManualClock clock;
  clock.now = 10'000;
  ArrivalLoop loop(clock, ArrivalTiming{kPeriod, 0, 500});
  // A foreign source clock: stamps far ahead of ours, then far behind the last cycle.
  int calls = 0;
  const auto wait = [&](int64_t, int64_t) {
    clock.now += 2000;
    return Arrival{true, ++calls == 1 ? 1'000'000'000 : -5};
  };
  std::vector<Cycle> cycles;
  loop.Run(wait, [&](const CycleInfo& c) {
    cycles.push_back({c.due_ns, c.now_ns, c.input_arrived});
    return cycles.size() == 2 ? CycleAction::kStop : CycleAction::kContinue;
  });
  EXPECT_EQ(cycles, (std::vector<Cycle>{{12'000, 12'000, true}, {12'000, 14'000, true}}));
  EXPECT_EQ(loop.overruns(), 1u) << "the second input is a period older than its cycle's end";
}

TEST(ArrivalLoop, FeedsTheTimingRecordWithItsTimeouts) {
  test::TestStack stack;
  HealthPublisher health(stack.name(), "p", kPeriod);
  auto record = std::make_unique<TimingRecord>();
  health.AttachTiming(record.get());
  ManualClock clock;
  ArrivalLoop loop(clock, ArrivalTiming{kPeriod, 0, 500}, &health);
  ScriptedWait wait{&clock, {100, -1, 4600}};
  // The input's time is the wake-up's reference: 100 → woke at 100 (the scripted wait wakes at once).
  RunCycles(loop, wait, 3);
  EXPECT_EQ(record->cycles, 3u);
  EXPECT_EQ(record->timeouts, 1u);
  EXPECT_EQ(record->misses, 0u);
  EXPECT_EQ(record->wake_late_us.count(), 3u);
}

// A shared-memory input channel of a test stack, and the message the waits read it into.
class InputChannel : public ::testing::Test {
 protected:
  void Publish(uint64_t value) {
    test::PatternMsg m{};
    m.Fill(value);
    writer_.Publish(m, value);
  }
  // Publishes `value` from another thread after 20 ms, storing the moment (monotonic ns) in *at if given.
  std::thread PublishLater(uint64_t value, std::atomic<int64_t>* at = nullptr) {
    return std::thread([this, value, at] {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      if (at) *at = MonotonicNowNs();
      Publish(value);
    });
  }

  test::TestStack stack_;
  ipc::LatestWriter<test::PatternMsg> writer_{stack_.name(), "in"};
  ipc::LatestReader<test::PatternMsg> reader_{stack_.name(), "in"};
  test::PatternMsg got_{};
};

using WaitForArrivalTest = InputChannel;
using ChainInputTest = InputChannel;
using WaitForNewInputTest = InputChannel;

TEST_F(WaitForArrivalTest, ReturnsANewInputNeverBeforeEarliest) {
  Publish(1);  // published before `earliest`: it must wait for it
  const int64_t earliest = MonotonicNowNs() + 20'000'000;
  const Arrival a = WaitForArrival(
      reader_, &got_, [](const test::PatternMsg& x) { return x.value == 1; }, earliest,
      earliest + 1'000'000'000);
  EXPECT_GE(MonotonicNowNs(), earliest);
  ASSERT_TRUE(a.arrived);
  EXPECT_EQ(got_.value, 1u);
  EXPECT_EQ(a.input_ns, reader_.published_at_ns());
}

TEST_F(WaitForArrivalTest, WakesForAnInputFromAnotherThread) {
  std::atomic<int64_t> published_at{0};
  std::thread publisher = PublishLater(7, &published_at);
  const int64_t start = MonotonicNowNs();
  const Arrival a = WaitForArrival(
      reader_, &got_, [](const test::PatternMsg& x) { return x.value == 7; }, start, start + 10'000'000'000);
  const int64_t woke = MonotonicNowNs();
  publisher.join();
  ASSERT_TRUE(a.arrived) << "the wait ended at its deadline without the input";
  EXPECT_EQ(got_.value, 7u);
  EXPECT_GE(a.input_ns, published_at.load());
  EXPECT_LE(a.input_ns, woke);
}

TEST_F(WaitForArrivalTest, ReturnsAtTheDeadlineWithoutAnInput) {
  const int64_t deadline = MonotonicNowNs() + 10'000'000;
  const Arrival a = WaitForArrival(
      reader_, &got_, [](const test::PatternMsg&) { return true; }, 0, deadline);
  EXPECT_FALSE(a.arrived);
  EXPECT_GE(MonotonicNowNs(), deadline);
}

TEST_F(ChainInputTest, OnTheGridItWaitsForTheInputOfThisPeriod) {
  uint64_t last_used = 0;
  ChainInput input(
      reader_, &got_, [&](const test::PatternMsg& x) { return x.value != last_used; }, 10'000'000'000);
  std::thread publisher = PublishLater(7);
  input.WaitOnGrid(MonotonicNowNs());
  publisher.join();
  EXPECT_EQ(got_.value, 7u) << "the wait returned before the input of its period, 10 s before its bound";
}

TEST_F(ChainInputTest, WithoutAGridWaitTheCycleTakesWhatIsThere) {
  // Following its input, or on the lockstep clock, a stage has no in-cycle wait: WaitOnGrid reads nothing.
  Publish(3);
  ChainInput input(
      reader_, &got_, [](const test::PatternMsg&) { return true; }, 0);
  input.WaitOnGrid(MonotonicNowNs());
  EXPECT_EQ(got_.value, 0u);
  const Arrival a = input(0, MonotonicNowNs() + 1'000'000'000);  // ArrivalLoop's wait reads it
  ASSERT_TRUE(a.arrived);
  EXPECT_EQ(got_.value, 3u);
}

TEST_F(WaitForNewInputTest, ReturnsFalseAtItsDeadlineWithTheNewestMessageRead) {
  Publish(5);
  const int64_t deadline = MonotonicNowNs() + 10'000'000;
  EXPECT_FALSE(WaitForNewInput(
      reader_, &got_, [](const test::PatternMsg& x) { return x.value != 5; }, deadline));
  EXPECT_GE(MonotonicNowNs(), deadline);
  EXPECT_EQ(got_.value, 5u) << "the newest message is read even when it is not new";
}

}  // namespace
}  // namespace locomanip::runtime
