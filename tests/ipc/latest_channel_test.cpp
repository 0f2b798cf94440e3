#include "ipc/latest_channel.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "alloc_guard.hpp"
#include "test_messages.hpp"
#include "test_stack.hpp"

namespace locomanip::test {
namespace {

using ipc::Freshness;
using ipc::LatestReader;
using ipc::LatestWriter;

TEST(LatestChannel, ReaderSeesNoDataUntilFirstPublish) {
  TestStack stack;
  LatestReader<PatternMsg> reader(stack.name(), "state");  // reader first: it creates the segment
  PatternMsg m{};
  EXPECT_FALSE(reader.Read(&m));
  EXPECT_EQ(reader.Check(0, 1000, &m), Freshness::kNoData);
  LatestWriter<PatternMsg> writer(stack.name(), "state");
  PatternMsg out{};
  out.Fill(7);
  writer.Publish(out, 100);
  ASSERT_TRUE(reader.Read(&m));
  EXPECT_EQ(m.value, 7u);
  EXPECT_EQ(m.header.seq, 1u);
  EXPECT_EQ(m.header.stamp_ns, 100);
  EXPECT_EQ(m.header.version, PatternMsg::kVersion);
}

// Replay's raw path: the recorded header (writer id, seq, stamp) reaches the reader unchanged, and Publish()
// after it still works on the same channel.
TEST(LatestChannel, PublishRawKeepsTheGivenHeader) {
  TestStack stack;
  LatestWriter<PatternMsg> writer(stack.name(), "state");
  LatestReader<PatternMsg> reader(stack.name(), "state");
  PatternMsg raw{};
  raw.Fill(11);
  raw.header.version = PatternMsg::kVersion;
  raw.header.writer_id = 4242;
  raw.header.seq = 1000;
  raw.header.stamp_ns = 123456789;
  for (int i = 0; i < 6; ++i) {  // more than the slot count: slots wrap as with Publish()
    raw.header.seq = 1000 + static_cast<uint64_t>(i);
    writer.PublishRaw(raw);
    PatternMsg m{};
    ASSERT_TRUE(reader.Read(&m));
    EXPECT_EQ(m.header.writer_id, 4242u);
    EXPECT_EQ(m.header.seq, 1000u + static_cast<uint64_t>(i));
    EXPECT_EQ(m.header.stamp_ns, 123456789);
    EXPECT_EQ(m.value, 11u);
  }
  PatternMsg out{};
  out.Fill(3);
  writer.Publish(out, 5);
  PatternMsg m{};
  ASSERT_TRUE(reader.Read(&m));
  EXPECT_EQ(m.value, 3u);
  EXPECT_EQ(m.header.seq, 7u);  // the channel's own count: six raw messages before it
  EXPECT_EQ(m.header.stamp_ns, 5);
}

TEST(LatestChannel, ReaderGetsNewestOfManyWrites) {
  TestStack stack;
  LatestWriter<PatternMsg> writer(stack.name(), "state");
  LatestReader<PatternMsg> reader(stack.name(), "state");
  PatternMsg m{};
  for (uint64_t i = 1; i <= 1000; ++i) {
    m.Fill(i);
    writer.Publish(m, static_cast<int64_t>(i));
  }
  PatternMsg got{};
  ASSERT_TRUE(reader.Read(&got));
  EXPECT_EQ(got.value, 1000u);
  EXPECT_EQ(got.header.seq, 1000u);
  EXPECT_TRUE(got.Consistent());
}

// The announcement time is this host's monotonic clock at the publish, whatever the message's own stamp
// (here a simulated 5 ns): what a consumer measures its wake-up latency against.
TEST(LatestChannel, PublishedAtIsTheMonotonicTimeOfTheNewestAnnouncement) {
  TestStack stack;
  LatestWriter<PatternMsg> writer(stack.name(), "state");
  LatestReader<PatternMsg> reader(stack.name(), "state");
  EXPECT_EQ(reader.published_at_ns(), 0);
  const auto monotonic = [] {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
  };
  PatternMsg m{};
  m.Fill(1);
  const int64_t before = monotonic();
  writer.Publish(m, 5);
  const int64_t after = monotonic();
  EXPECT_GE(reader.published_at_ns(), before);
  EXPECT_LE(reader.published_at_ns(), after);
  const int64_t first = reader.published_at_ns();
  writer.Publish(m, 5);
  EXPECT_GE(reader.published_at_ns(), first);
  EXPECT_GE(reader.published_at_ns(), after);
}

TEST(LatestChannel, FreshnessFollowsTheCallersClock) {
  TestStack stack;
  LatestWriter<PatternMsg> writer(stack.name(), "state");
  LatestReader<PatternMsg> reader(stack.name(), "state");
  PatternMsg m{};
  m.Fill(1);
  writer.Publish(m, 1'000'000);
  EXPECT_EQ(reader.Check(1'500'000, 1'000'000, &m), Freshness::kFresh);
  EXPECT_EQ(reader.Check(2'000'001, 1'000'000, &m), Freshness::kStale);  // writer (this process) is alive
}

// A stamp from the future is not fresh for ever: beyond the process's skew bound it is kAhead (a clock step,
// or a writer on another clock), within it fresh (a reader that took its time just before the writer
// published).
TEST(LatestChannel, AStampAheadOfTheReaderBeyondTheSkewBoundIsNotFresh) {
  TestStack stack;
  LatestWriter<PatternMsg> writer(stack.name(), "state");
  LatestReader<PatternMsg> reader(stack.name(), "state");
  PatternMsg m{};
  const int64_t now = 100'000'000'000;
  EXPECT_EQ(ipc::MaxClockSkewNs(), ipc::kDefaultMaxClockSkewNs);
  writer.Publish(m, now + ipc::kDefaultMaxClockSkewNs);
  EXPECT_EQ(reader.Check(now, 1'000'000, &m), Freshness::kFresh);
  writer.Publish(m, now + ipc::kDefaultMaxClockSkewNs + 1);
  EXPECT_EQ(reader.Check(now, 1'000'000, &m), Freshness::kAhead);
  writer.Publish(m, now + 10LL * 365 * 86400 * 1'000'000'000LL);  // the replayer's old trick
  EXPECT_EQ(reader.Check(now, 1'000'000, &m), Freshness::kAhead);
  EXPECT_STREQ(ipc::ToString(Freshness::kAhead), "ahead");
  // The bound is the process's setting (--max-clock-skew-ms): 0 admits no future stamp at all.
  ipc::SetMaxClockSkewNs(0);
  writer.Publish(m, now + 1);
  EXPECT_EQ(reader.Check(now, 1'000'000, &m), Freshness::kAhead);
  writer.Publish(m, now);
  EXPECT_EQ(reader.Check(now, 1'000'000, &m), Freshness::kFresh);
  ipc::SetMaxClockSkewNs(ipc::kDefaultMaxClockSkewNs);
}

TEST(LatestChannel, ReleasedWriterIsReportedGoneOnceDataIsStale) {
  TestStack stack;
  LatestReader<PatternMsg> reader(stack.name(), "state");
  {
    LatestWriter<PatternMsg> writer(stack.name(), "state");
    PatternMsg m{};
    writer.Publish(m, 0);
  }
  PatternMsg m{};
  EXPECT_EQ(reader.Check(10, 1'000, &m), Freshness::kFresh);  // fresh data is still fresh
  EXPECT_EQ(reader.Check(10'000, 1'000, &m), Freshness::kWriterGone);
}

TEST(LatestChannel, RestartedWriterContinuesTheSequence) {
  TestStack stack;
  LatestReader<PatternMsg> reader(stack.name(), "state");
  PatternMsg m{};
  {
    LatestWriter<PatternMsg> w(stack.name(), "state");
    for (int i = 0; i < 5; ++i) w.Publish(m, i);
  }
  LatestWriter<PatternMsg> w2(stack.name(), "state");
  w2.Publish(m, 6);
  PatternMsg got{};
  ASSERT_TRUE(reader.Read(&got));
  EXPECT_EQ(got.header.seq, 6u);
}

TEST(LatestChannel, PublishAndReadDoNotAllocate) {
  TestStack stack;
  LatestWriter<PatternMsg> writer(stack.name(), "state");
  LatestReader<PatternMsg> reader(stack.name(), "state");
  PatternMsg m{}, got{};
  writer.Publish(m, 0);
  AllocationGuard guard;
  for (int i = 0; i < 1000; ++i) {
    m.Fill(static_cast<uint64_t>(i));
    writer.Publish(m, i);
    ASSERT_TRUE(reader.Read(&got));
    (void)reader.Check(i, 10, &got);
  }
  EXPECT_EQ(guard.allocations(), 0u);
}

TEST(LatestChannel, WaitForUpdateReturnsOnPublishAndTimesOut) {
  TestStack stack;
  LatestWriter<PatternMsg> writer(stack.name(), "state");
  LatestReader<PatternMsg> reader(stack.name(), "state");
  EXPECT_EQ(reader.WaitForUpdate(0, 2'000'000), 0u);  // timeout, nothing published
  PatternMsg m{};
  writer.Publish(m, 0);
  EXPECT_EQ(reader.WaitForUpdate(0, 2'000'000), 1u);
}

}  // namespace
}  // namespace locomanip::test

namespace locomanip::test {
namespace {
// The no-allocation tests above are only meaningful if the guard really counts.
TEST(AllocationGuard, CountsHeapAllocationsOnThisThread) {
  AllocationGuard guard;
  auto* p = new int(3);
  std::vector<double> v(100);
  delete p;
  EXPECT_GE(guard.allocations(), 2u);
}
}  // namespace
}  // namespace locomanip::test
