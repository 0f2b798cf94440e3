// The periodic loop's phase-keeping overrun accounting, and the lockstep clock's protocol across real processes:
// rank order within an instant, time advancing only when every due cycle is done, eviction of a stalled one.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <thread>
#include <vector>

#include "../ipc/test_stack.hpp"
#include "daemon/runtime/lockstep_clock.hpp"
#include "daemon/runtime/periodic_loop.hpp"
#include "ipc/ring_channel.hpp"
#include "manual_clock.hpp"

namespace locomanip::runtime {
namespace {

using test::ManualClock;

TEST(PeriodicLoop, OverrunSkipsWholeCyclesAndKeepsThePhase) {
  ManualClock clock;
  PeriodicLoop loop(clock, 1000);
  std::vector<int64_t> dues;
  loop.Run([&](const CycleInfo& c) {
    dues.push_back(c.due_ns);
    if (c.index == 2) clock.now += 3500;  // this cycle's body takes 3.5 periods
    return dues.size() == 6 ? CycleAction::kStop : CycleAction::kContinue;
  });
  // Cycles at 0, 1000, 2000 (overruns to 5500), then 6000, 7000, 8000: 3000, 4000, 5000 skipped, phase kept.
  EXPECT_EQ(dues, (std::vector<int64_t>{0, 1000, 2000, 6000, 7000, 8000}));
  EXPECT_EQ(loop.skipped(), 3u);
  EXPECT_EQ(loop.overruns(), 1u);
  EXPECT_EQ(loop.cycles(), 6u);
}

TEST(PeriodicLoop, StartsOnTheRateGridSoSameRateProcessesTickTogether) {
  ManualClock clock;
  clock.now = 1234;
  PeriodicLoop loop(clock, 1000);
  int64_t first = -1;
  loop.Run([&](const CycleInfo& c) {
    first = c.due_ns;
    return CycleAction::kStop;
  });
  EXPECT_EQ(first, 2000);
}

TEST(PeriodicLoop, AnOffsetShiftsTheWholeGridAndKeepsItsPeriod) {
  ManualClock clock;
  PeriodicLoop loop(clock, 1000, nullptr, 300);
  std::vector<int64_t> dues;
  loop.Run([&](const CycleInfo& c) {
    dues.push_back(c.due_ns);
    if (c.index == 1) clock.now += 2500;  // an overrun: whole periods skipped, the offset kept
    return dues.size() == 4 ? CycleAction::kStop : CycleAction::kContinue;
  });
  EXPECT_EQ(dues, (std::vector<int64_t>{300, 1300, 4300, 5300}));

  ManualClock later;
  later.now = 1234;
  PeriodicLoop from_later(later, 1000, nullptr, 300);
  int64_t first = -1;
  from_later.Run([&](const CycleInfo& c) {
    first = c.due_ns;
    return CycleAction::kStop;
  });
  EXPECT_EQ(first, 1300);
}

struct OrderEvent {
  static constexpr char kTypeName[] = "test.OrderEvent";
  static constexpr uint32_t kVersion = 1;
  ipc::MsgHeader header;
  int64_t sim_time;
  int64_t who;  // rank * 100 + id
};

// Waits (a hang bound of 60 s) until `count` participants of the stack's clock are registered and parked in
// their first WaitUntil (next_due set), instead of sleeping for a time that a loaded machine may exceed: a
// participant that is not waiting yet when time starts would begin on a later grid instant.
bool WaitForParked(const std::string& stack, std::size_t count) {
  const int64_t give_up = MonotonicNowNs() + 60'000'000'000;
  for (;;) {
    std::size_t parked = 0;
    for (const auto& p : InspectLockstepClock(stack, nullptr, nullptr, nullptr))
      if (p.next_due_ns != INT64_MAX) ++parked;
    if (parked >= count) return true;
    if (MonotonicNowNs() > give_up) return false;
    usleep(1000);
  }
}

// Participants in three processes (500 Hz, 1 kHz, 60 Hz) log the time of every cycle into their own ring; with
// the master advancing 1 ms per step each must run exactly at its due times — the 60 Hz one at the first step at
// or after k/60 s.
TEST(LockstepClock, EveryParticipantRunsExactlyAtItsDueTimes) {
  test::TestStack stack;
  struct Spec {
    int rank;
    int64_t period;
  };
  const std::vector<Spec> specs{{2, 2'000'000}, {0, 1'000'000}, {1, 16'666'667}};
  const std::vector<double> exact{2e6, 1e6, 1e9 / 60.0};
  std::vector<pid_t> kids;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    pid_t p = fork();
    if (p == 0) {
      LockstepClock clock(stack.name(), "p" + std::to_string(i), specs[i].period, specs[i].rank);
      // Each participant appends to its own ring: rings are single-producer.
      ipc::RingWriter<OrderEvent> mine(stack.name(), "log" + std::to_string(i), 4096);
      PeriodicLoop loop(clock, exact[i]);
      loop.Run([&](const CycleInfo& c) {
        OrderEvent e{};
        e.sim_time = c.now_ns;
        e.who = specs[i].rank;
        mine.Push(e, c.now_ns);
        return c.now_ns >= 100'000'000 ? CycleAction::kStop : CycleAction::kContinue;
      });
      _exit(0);
    }
    kids.push_back(p);
  }
  std::vector<std::unique_ptr<ipc::RingReader<OrderEvent>>> logs;
  for (std::size_t i = 0; i < specs.size(); ++i)
    logs.push_back(std::make_unique<ipc::RingReader<OrderEvent>>(stack.name(), "log" + std::to_string(i), 4096,
                                                                 ipc::RingStartAt::kOldestRetained));
  {
    LockstepMaster master(stack.name());
    ASSERT_TRUE(WaitForParked(stack.name(), 3));
    for (int64_t t = 0; t <= 100'000'000; t += 1'000'000) ASSERT_TRUE(master.AdvanceTo(t));
  }
  for (pid_t p : kids) {
    int status;
    waitpid(p, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  std::vector<std::vector<int64_t>> times(specs.size());
  for (std::size_t i = 0; i < specs.size(); ++i) {
    OrderEvent e;
    while (logs[i]->TryRead(&e)) times[i].push_back(e.sim_time);
  }
  EXPECT_EQ(times[1].size(), 101u);   // 1 kHz over [0, 100] ms
  EXPECT_EQ(times[0].size(), 51u);    // 500 Hz
  // 60 Hz: due at k·16.67 ms, run at the first master step at or after it: 0, 17, 34, 50, 67, 84, 100.
  EXPECT_EQ(times[2], (std::vector<int64_t>{0, 17'000'000, 34'000'000, 50'000'000, 67'000'000, 84'000'000,
                                            100'000'000}));
  for (std::size_t k = 0; k < times[1].size(); ++k) EXPECT_EQ(times[1][k], static_cast<int64_t>(k) * 1'000'000);
}

// Rank order within one instant: a rank-1 participant always sees what the rank-0 participant published at the
// same simulated instant — the property that makes a lockstep run deterministic.
TEST(LockstepClock, HigherRankSeesWhatLowerRankWroteAtTheSameInstant) {
  test::TestStack stack;
  pid_t writer = fork();
  if (writer == 0) {
    LockstepClock clock(stack.name(), "writer", 2'000'000, 0);
    ipc::RingWriter<OrderEvent> w(stack.name(), "feed", 1024);
    PeriodicLoop loop(clock, 2'000'000);
    loop.Run([&](const CycleInfo& c) {
      OrderEvent e{};
      e.sim_time = c.now_ns;
      w.Push(e, c.now_ns);
      return c.now_ns >= 50'000'000 ? CycleAction::kStop : CycleAction::kContinue;
    });
    _exit(0);
  }
  pid_t reader = fork();
  if (reader == 0) {
    LockstepClock clock(stack.name(), "reader", 2'000'000, 1);
    ipc::RingReader<OrderEvent> r(stack.name(), "feed", 1024, ipc::RingStartAt::kOldestRetained);
    PeriodicLoop loop(clock, 2'000'000);
    int bad = 0;
    loop.Run([&](const CycleInfo& c) {
      OrderEvent e{}, newest{};
      bool any = false;
      while (r.TryRead(&e)) {
        newest = e;
        any = true;
      }
      if (!any || newest.sim_time != c.now_ns) ++bad;
      return c.now_ns >= 50'000'000 ? CycleAction::kStop : CycleAction::kContinue;
    });
    _exit(bad == 0 ? 0 : 1);
  }
  {
    LockstepMaster master(stack.name());
    ASSERT_TRUE(WaitForParked(stack.name(), 2));
    for (int64_t t = 0; t <= 50'000'000; t += 1'000'000) ASSERT_TRUE(master.AdvanceTo(t));
  }
  int status;
  waitpid(writer, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  waitpid(reader, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "rank 1 must see rank 0's message of the instant";
}

// A participant that comes up before the master (it then creates the clock segment, zero-filled: "time 0, rank 0's
// turn") must not run its first cycle until the master exists and advances time: otherwise a driver's cycle of
// instant 0 ran before the stack was armed and before the simulator published the state of instant 0, and
// whether it did depended on which process started first (found as seed-to-seed differences under load).
TEST(LockstepClock, ParticipantStartedBeforeTheMasterWaitsForItsFirstAdvance) {
  test::TestStack stack;
  pid_t p = fork();
  if (p == 0) {
    LockstepClock clock(stack.name(), "early", 1'000'000, 0);
    ipc::RingWriter<OrderEvent> mine(stack.name(), "early", 1024);
    PeriodicLoop loop(clock, 1'000'000);
    loop.Run([&](const CycleInfo& c) {
      OrderEvent e{};
      e.sim_time = c.now_ns;
      e.who = MonotonicNowNs();
      mine.Push(e, c.now_ns);
      return c.now_ns >= 5'000'000 ? CycleAction::kStop : CycleAction::kContinue;
    });
    _exit(0);
  }
  ipc::RingReader<OrderEvent> log(stack.name(), "early", 1024, ipc::RingStartAt::kOldestRetained);
  // The participant has registered and reached its first WaitUntil before any master exists (checked, not
  // assumed); then it gets every chance to run a cycle early (a bug would show here; a correct clock never
  // runs one, however long this lasts).
  ASSERT_TRUE(WaitForParked(stack.name(), 1));
  usleep(100'000);
  OrderEvent e;
  EXPECT_FALSE(log.TryRead(&e)) << "a cycle ran at t = " << e.sim_time << " before any master existed";
  int64_t master_created = 0;
  std::vector<int64_t> times;
  {
    LockstepMaster master(stack.name());
    master_created = MonotonicNowNs();
    ASSERT_TRUE(master.WaitForParticipants(1, 60'000'000'000LL));
    for (int64_t t = 0; t <= 5'000'000; t += 1'000'000) ASSERT_TRUE(master.AdvanceTo(t));
  }
  int status;
  waitpid(p, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  while (log.TryRead(&e)) {
    times.push_back(e.sim_time);
    EXPECT_GE(e.who, master_created) << "cycle of t = " << e.sim_time << " ran before the master existed";
  }
  EXPECT_EQ(times, (std::vector<int64_t>{0, 1'000'000, 2'000'000, 3'000'000, 4'000'000, 5'000'000}));
}

// A participant that has registered (as every process does when its context is built, before it declares
// itself ready) but whose loop has not reached its first WaitUntil: it enters the loop only when `go` is set,
// and keeps the clock times of its first three cycles.
class LateParticipant {
 public:
  explicit LateParticipant(const std::string& stack) {
    thread_ = std::thread([this, stack] {
      LockstepClock clock(stack, "late", 1'000'000, 0);
      registered = true;
      while (!go) usleep(1000);
      PeriodicLoop loop(clock, 1'000'000);
      loop.Run([&](const CycleInfo& c) {
        times.push_back(c.now_ns);
        return times.size() == 3 ? CycleAction::kStop : CycleAction::kContinue;
      });
      done = true;
    });
    while (!registered) usleep(1000);
  }
  // Advances the master 1 ms at a time from `from` until the participant's three cycles are done.
  void RunOut(LockstepMaster& master, int64_t from) {
    for (int64_t t = from; !done && t < 60'000'000'000LL; t += 1'000'000) ASSERT_TRUE(master.AdvanceTo(t));
    thread_.join();
  }
  ~LateParticipant() {
    if (thread_.joinable()) thread_.join();
  }
  std::atomic<bool> registered{false}, go{false}, done{false};
  std::vector<int64_t> times;  // read after RunOut

 private:
  std::thread thread_;
};

// The race this guards against (seen: a replay under load whose controller began 2.4 s of simulated time
// late): AdvanceTo does not wait for a registered participant that is not yet in its first WaitUntil, so
// time runs on without it and its first cycle comes at a later instant, however much later the machine's
// load makes it. WaitForParked closes it: it names the participant that is not waiting yet, returns once it
// is, and the first cycle then runs at the first instant.
TEST(LockstepClock, WaitForParkedHoldsTheStartUntilAReadyParticipantReachesItsLoop) {
  {
    SCOPED_TRACE("without WaitForParked: the participant misses the first instants");
    test::TestStack stack;
    LockstepMaster master(stack.name(), 0, 60'000'000'000LL);
    LateParticipant late(stack.name());
    for (int64_t t = 0; t <= 3'000'000; t += 1'000'000) ASSERT_TRUE(master.AdvanceTo(t));  // does not wait
    late.go = true;
    late.RunOut(master, 4'000'000);
    ASSERT_EQ(late.times.size(), 3u);
    EXPECT_GE(late.times.front(), 4'000'000);
  }
  {
    SCOPED_TRACE("with WaitForParked: the first cycle runs at the first instant");
    test::TestStack stack;
    LockstepMaster master(stack.name(), 0, 60'000'000'000LL);
    LateParticipant late(stack.name());
    std::string not_parked;
    EXPECT_FALSE(master.WaitForParked(20'000'000, &not_parked));
    EXPECT_EQ(not_parked, "late");
    late.go = true;
    ASSERT_TRUE(master.WaitForParked(60'000'000'000LL));
    late.RunOut(master, 0);
    EXPECT_EQ(late.times, (std::vector<int64_t>{0, 1'000'000, 2'000'000}));
  }
}

// A participant that stops (SIGSTOP) in a cycle is evicted after the 200 ms bound and time goes on without
// it. The bound is wall time, so on a loaded machine a participant that is merely slow may be evicted too (it
// then re-joins at the next instant, PeriodicLoop counts it): the count asserted is the one that follows from
// the protocol whatever the schedule — the stop's eviction plus those the participant itself saw before it —
// and the wait is bounded below (it waited the eviction bound, not forever), never above.
TEST(LockstepClock, StalledParticipantIsEvictedAndTimeGoesOn) {
  test::TestStack stack;
  int report[2];
  ASSERT_EQ(pipe(report), 0);
  pid_t p = fork();
  if (p == 0) {
    close(report[0]);
    LockstepClock clock(stack.name(), "staller", 1'000'000, 0);
    PeriodicLoop loop(clock, 1'000'000);
    loop.Run([&](const CycleInfo& c) {
      if (c.now_ns >= 5'000'000) {  // its first cycle at or after 5 ms, whatever it missed before
        const uint64_t seen = loop.evictions();
        if (write(report[1], &seen, sizeof(seen)) != static_cast<ssize_t>(sizeof(seen))) _exit(3);
        raise(SIGSTOP);
      }
      return CycleAction::kContinue;
    });
    _exit(0);
  }
  close(report[1]);
  struct Killer {
    pid_t pid;
    ~Killer() {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  } killer{p};
  LockstepMaster master(stack.name(), 0, 200'000'000);
  ASSERT_TRUE(WaitForParked(stack.name(), 1));
  const int64_t t0 = MonotonicNowNs();
  const int64_t give_up = t0 + 60'000'000'000;  // a hang bound
  bool stopped = false;
  int64_t t = 0;
  // Time goes on until the participant has stopped and 20 instants beyond; a participant evicted for slowness
  // before 5 ms re-joins on a later instant and stops there.
  for (int64_t stopped_at = -1;
       (stopped_at < 0 || t <= stopped_at + 20'000'000) && MonotonicNowNs() < give_up; t += 1'000'000) {
    ASSERT_TRUE(master.AdvanceTo(t));
    if (!stopped) {
      int status = 0;
      stopped = waitpid(p, &status, WUNTRACED | WNOHANG) == p && WIFSTOPPED(status);
      if (stopped) stopped_at = t;
    }
  }
  ASSERT_TRUE(stopped) << "the participant never reached its stop";
  uint64_t seen_before_stop = 0;
  ASSERT_EQ(read(report[0], &seen_before_stop, sizeof(seen_before_stop)),
            static_cast<ssize_t>(sizeof(seen_before_stop)));
  close(report[0]);
  std::printf(
      "[ stats    ] evictions %llu (%llu before the stop), time went on to %.0f ms in %.0f ms of wall time\n",
      static_cast<unsigned long long>(master.evictions()), static_cast<unsigned long long>(seen_before_stop),
      static_cast<double>(t) * 1e-6, static_cast<double>(MonotonicNowNs() - t0) * 1e-6);
  EXPECT_EQ(master.evictions(), 1 + seen_before_stop);
  bool evicted = false;
  for (const auto& info : master.Participants()) evicted = evicted || (info.pid == p && info.evicted);
  EXPECT_TRUE(evicted) << "a stopped participant cannot re-join: it stays evicted";
  EXPECT_GE(MonotonicNowNs() - t0, 200'000'000);  // it waited the eviction bound, not forever
}

TEST(LockstepClock, DeadParticipantIsDroppedWithoutWaitingForEviction) {
  test::TestStack stack;
  pid_t p = fork();
  if (p == 0) {
    LockstepClock clock(stack.name(), "crasher", 1'000'000, 0);
    PeriodicLoop loop(clock, 1'000'000);
    loop.Run([&](const CycleInfo& c) {
      if (c.now_ns == 3'000'000) abort();
      return CycleAction::kContinue;
    });
    _exit(0);
  }
  // The eviction bound (60 s) only bounds a hang: a death is noticed by liveness, never by waiting that long.
  LockstepMaster master(stack.name(), 0, 60'000'000'000LL);
  ASSERT_TRUE(WaitForParked(stack.name(), 1));
  for (int64_t t = 0; t <= 10'000'000; t += 1'000'000) ASSERT_TRUE(master.AdvanceTo(t));
  EXPECT_EQ(master.evictions(), 0u);
  waitpid(p, nullptr, 0);
}

}  // namespace
}  // namespace locomanip::runtime
