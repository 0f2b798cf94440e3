// Stress tests across real processes (fork): millions of messages through the latest-value channel and the ring,
// with every payload word checked for tearing, exact ring-loss accounting, and writers killed with SIGKILL at
// arbitrary instructions. Exit codes of the child processes carry their verdicts.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <new>
#include <optional>
#include <random>
#include <vector>

#include "ipc/channel_peek.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/ring_channel.hpp"
#include "test_messages.hpp"
#include "test_stack.hpp"

namespace locomanip::test {
namespace {

int64_t MonotonicNs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec * 1'000'000'000LL + ts.tv_nsec;
}

int WaitExit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 100 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

constexpr uint64_t kMessages = 2'000'000;

// The writer must overlap the readers to test anything. How much two processes overlap in a fixed number of
// writes depends on the scheduler (on a loaded machine a reader may sleep through all of them), so the writer
// goes on past kMessages until both readers have made 1000 reads, then publishes the last value; the overlap
// is guaranteed, not hoped for. One reader is typed (LatestReader<T>), the other type-erased (ChannelPeek,
// its slot layout from the segment header): one seqlock read, reached both ways (ipc/latest_read.hpp).
TEST(CrossProcessStress, LatestChannelNeverDeliversATornMessage) {
  TestStack stack;
  ipc::LatestReader<PatternMsg> create(stack.name(), "state");  // segment exists before the children start
  struct Progress {
    std::atomic<uint64_t> reads[2];
    std::atomic<uint64_t> last_value;  // 0 until the writer has published its last message
  };
  void* mem = mmap(nullptr, sizeof(Progress), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  ASSERT_NE(mem, MAP_FAILED);
  auto* progress = new (mem) Progress{};
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  std::vector<pid_t> readers;
  for (int r = 0; r < 2; ++r) {
    pid_t p = fork();
    if (p == 0) {
      ipc::LatestReader<PatternMsg> reader(stack.name(), "state");
      std::optional<ipc::ChannelPeek> peek = ipc::ChannelPeek::Open(stack.name(), "state");
      if (!peek) _exit(5);
      const char c = 1;  // attached: the writer may start
      (void)!write(ready[1], &c, 1);
      PatternMsg m{};
      uint64_t last = 0, reads = 0;
      for (;;) {
        const uint64_t end = progress->last_value.load(std::memory_order_acquire);
        if (end != 0 && last >= end) break;
        if (!(r == 0 ? reader.Read(&m) : peek->ReadBytes(&m))) continue;
        ++reads;
        progress->reads[r].store(reads, std::memory_order_relaxed);
        if (!m.Consistent()) _exit(1);                 // torn payload
        if (m.value < last) _exit(2);                  // went back in time
        if (m.header.seq != m.value) _exit(3);         // header and payload from different writes
        last = m.value;
      }
      _exit(reads > 1000 ? 0 : 4);
    }
    readers.push_back(p);
  }
  for (int r = 0; r < 2; ++r) {
    char c;
    ASSERT_EQ(read(ready[0], &c, 1), 1);
  }
  pid_t writer = fork();
  if (writer == 0) {
    ipc::LatestWriter<PatternMsg> w(stack.name(), "state");
    PatternMsg m{};
    for (uint64_t i = 1;; ++i) {
      m.Fill(i);
      w.Publish(m, static_cast<int64_t>(i));
      if (i >= kMessages && progress->reads[0].load(std::memory_order_relaxed) > 1000 &&
          progress->reads[1].load(std::memory_order_relaxed) > 1000) {
        progress->last_value.store(i, std::memory_order_release);
        break;
      }
    }
    _exit(0);
  }
  EXPECT_EQ(WaitExit(writer), 0);
  for (pid_t p : readers)
    EXPECT_EQ(WaitExit(p), 0) << "1 torn, 2 out of order, 3 header/payload mismatch, 5 no peek";
  munmap(mem, sizeof(Progress));
}

TEST(CrossProcessStress, RingDeliversOrCountsAsLostEveryMessageExactly) {
  TestStack stack;
  constexpr uint32_t kCapacity = 1024;
  ipc::RingReader<PatternMsg> create(stack.name(), "events", kCapacity);
  int pipes[2][2];
  int ready[2], lapped[2];
  ASSERT_EQ(pipe(ready), 0);
  ASSERT_EQ(pipe(lapped), 0);
  std::vector<pid_t> readers;
  for (int r = 0; r < 2; ++r) {
    ASSERT_EQ(pipe(pipes[r]), 0);
    pid_t p = fork();
    if (p == 0) {
      ipc::RingReader<PatternMsg> reader(stack.name(), "events", kCapacity, ipc::RingStartAt::kOldestRetained);
      // Attached with its cursor at message 0: only now may the writer start (a reader attaching later starts at
      // the oldest retained message by design, and what it never saw would not be a loss).
      const char c = 1;
      (void)!write(ready[1], &c, 1);
      PatternMsg m{};
      uint64_t last = 0, delivered = 0, gaps = 0;
      // Reader 1 deliberately falls behind to force overwrites: after its first message it waits until the
      // writer has pushed more than the ring holds (so the loss is certain, whatever the scheduling), then
      // dawdles.
      while (last < kMessages) {
        if (!reader.TryRead(&m)) continue;
        if (!m.Consistent()) _exit(1);
        if (m.value <= last) _exit(2);
        gaps += m.value - last - 1;
        last = m.value;
        ++delivered;
        if (r == 1 && delivered == 1) {
          char lap;
          if (read(lapped[0], &lap, 1) != 1) _exit(4);
        }
        if (r == 1 && delivered % 64 == 0) usleep(50);
      }
      uint64_t report[3] = {delivered, reader.lost(), gaps};
      (void)!write(pipes[r][1], report, sizeof(report));
      _exit(0);
    }
    readers.push_back(p);
  }
  for (int r = 0; r < 2; ++r) {
    char c;
    ASSERT_EQ(read(ready[0], &c, 1), 1);
  }
  pid_t writer = fork();
  if (writer == 0) {
    ipc::RingWriter<PatternMsg> w(stack.name(), "events", kCapacity);
    PatternMsg m{};
    for (uint64_t i = 1; i <= kMessages; ++i) {
      m.Fill(i);
      w.Push(m, 0);
      if (i == 2 * kCapacity) {
        const char c = 1;
        (void)!write(lapped[1], &c, 1);
      }
    }
    _exit(0);
  }
  EXPECT_EQ(WaitExit(writer), 0);
  for (int r = 0; r < 2; ++r) {
    ASSERT_EQ(WaitExit(readers[r]), 0) << "reader " << r << ": 1 torn, 2 out of order";
    uint64_t report[3] = {};
    ASSERT_EQ(read(pipes[r][0], report, sizeof(report)), static_cast<ssize_t>(sizeof(report)));
    EXPECT_EQ(report[0] + report[1], kMessages) << "reader " << r << " delivered " << report[0] << " lost "
                                                << report[1];
    EXPECT_EQ(report[1], report[2]) << "lost count must equal the gaps actually seen";
    if (r == 1) {
      EXPECT_GT(report[1], 0u) << "the slow reader was meant to fall behind";
    }
  }
}

// A writer publishing as fast as it can is SIGKILLed at random moments (so usually in the middle of a write).
// The reader must keep delivering only complete messages, report "writer gone" within the staleness bound, and
// see a restarted writer resume the channel with a continuing sequence.
TEST(CrossProcessStress, KilledWriterIsDetectedAndARestartedWriterResumesTheChannel) {
  TestStack stack;
  ipc::LatestReader<PatternMsg> reader(stack.name(), "state");
  std::mt19937 rng(1234);
  std::uniform_int_distribution<int> run_us(2'000, 30'000);
  constexpr int64_t kMaxAge = 20'000'000;  // 20 ms
  uint64_t last_seq = 0;
  std::vector<int64_t> detect_ns;
  for (int round = 0; round < 20; ++round) {
    pid_t w = fork();
    if (w == 0) {
      ipc::LatestWriter<PatternMsg> writer(stack.name(), "state");
      PatternMsg m{};
      for (uint64_t i = 1;; ++i) {
        m.Fill(i);
        writer.Publish(m, MonotonicNs());
      }
    }
    // Wait for the new writer's first message.
    PatternMsg m{};
    const int64_t start = MonotonicNs();
    while (reader.Check(MonotonicNs(), kMaxAge, &m) != ipc::Freshness::kFresh || m.header.seq <= last_seq) {
      ASSERT_LT(MonotonicNs() - start, 60'000'000'000LL)
          << "restarted writer did not resume";  // a hang bound
    }
    usleep(static_cast<useconds_t>(run_us(rng)));
    kill(w, SIGKILL);
    const int64_t killed_at = MonotonicNs();
    WaitExit(w);
    ipc::Freshness f;
    while ((f = reader.Check(MonotonicNs(), kMaxAge, &m)) != ipc::Freshness::kWriterGone) {
      ASSERT_TRUE(m.Consistent());
      ASSERT_LT(MonotonicNs() - killed_at, 60'000'000'000LL) << "writer death not reported";  // a hang bound
    }
    detect_ns.push_back(MonotonicNs() - killed_at);
    ASSERT_TRUE(m.Consistent()) << "last message after a kill must be complete";
    EXPECT_GT(m.header.seq, last_seq);
    last_seq = m.header.seq;
  }
  // Detection takes the staleness threshold plus scheduling noise: a benchmark figure, printed and recorded,
  // never asserted (the reader's own wait above only bounds a hang).
  std::sort(detect_ns.begin(), detect_ns.end());
  std::printf("writer-gone detection after SIGKILL: median %.1f ms, max %.1f ms (threshold %.0f ms)\n",
              detect_ns[detect_ns.size() / 2] / 1e6, detect_ns.back() / 1e6, kMaxAge / 1e6);
  RecordProperty("detect_median_ms", std::to_string(detect_ns[detect_ns.size() / 2] / 1e6));
  RecordProperty("detect_max_ms", std::to_string(detect_ns.back() / 1e6));
}

}  // namespace
}  // namespace locomanip::test
