// The one read of each channel kind (ipc/latest_read.hpp, ipc/ring_read.hpp) seen from the type-erased side:
// a layout computed from the segment header's sizes alone is the typed slot struct's, for messages whose
// payload ends anywhere in a cache line, and ChannelPeek (which knows only the header) reads what
// LatestReader<T> reads. The concurrent cases are the stress tests' (cross_process_stress_test.cpp).
#include <gtest/gtest.h>

#include <cstring>
#include <optional>
#include <string>
#include <utility>

#include "alloc_guard.hpp"
#include "ipc/channel_peek.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/ring_channel.hpp"
#include "test_messages.hpp"
#include "test_stack.hpp"

namespace locomanip::test {
namespace {

// Messages of 1 to 9 words after the header: the payload of a latest slot ends at every 8-byte offset of a
// cache line, across the boundary where the slot stride grows by a line.
template <std::size_t kWords>
struct WordsMsg {
  static constexpr char kTypeName[] = "test.WordsMsg";
  static constexpr uint32_t kVersion = static_cast<uint32_t>(kWords);
  ipc::MsgHeader header;
  uint64_t words[kWords];
};

template <std::size_t... kWords>
constexpr bool LayoutsMatchTheTypedSlots(std::index_sequence<kWords...>) {
  return ((ipc::LatestLayout::ForMessageSize(sizeof(WordsMsg<kWords + 1>)).slot_stride ==
               sizeof(ipc::detail::LatestSlot<WordsMsg<kWords + 1>>) &&
           ipc::RingLayout::For(sizeof(WordsMsg<kWords + 1>), 1).slot_stride ==
               sizeof(ipc::detail::RingSlot<WordsMsg<kWords + 1>>)) &&
          ...);
}
static_assert(LayoutsMatchTheTypedSlots(std::make_index_sequence<9>{}));
// The whole segment: header, control lines, the typed slots.
static_assert(ipc::LatestLayout::Of<PatternMsg>().segment_size() ==
              sizeof(ipc::SegmentHeader) + sizeof(ipc::detail::LatestControl) +
                  ipc::kLatestSlots * sizeof(ipc::detail::LatestSlot<PatternMsg>));
static_assert(ipc::RingLayout::Of<PatternMsg>(16).segment_size() ==
              sizeof(ipc::SegmentHeader) + sizeof(ipc::detail::RingControl) +
                  16 * sizeof(ipc::detail::RingSlot<PatternMsg>));

template <std::size_t kWords>
void ExpectPeekReadsWhatTheTypedReaderReads(const std::string& stack) {
  using Msg = WordsMsg<kWords>;
  const std::string channel = "words" + std::to_string(kWords);
  ipc::LatestWriter<Msg> writer(stack, channel);
  ipc::LatestReader<Msg> reader(stack, channel);
  std::optional<ipc::ChannelPeek> peek = ipc::ChannelPeek::Open(stack, channel);
  ASSERT_TRUE(peek.has_value()) << channel;
  ASSERT_EQ(peek->message_size(), sizeof(Msg));
  Msg m{};
  for (uint64_t i = 1; i <= 2 * ipc::kLatestSlots + 1; ++i) {  // every slot, twice
    for (std::size_t w = 0; w < kWords; ++w) m.words[w] = i * 100 + w;
    writer.Publish(m, static_cast<int64_t>(i));
    Msg typed{}, erased{};
    ipc::MsgHeader header{};
    ASSERT_TRUE(reader.Read(&typed));
    ASSERT_TRUE(peek->ReadBytes(&erased));
    ASSERT_TRUE(peek->ReadHeader(&header));
    EXPECT_EQ(std::memcmp(&typed, &erased, sizeof(Msg)), 0) << channel << " message " << i;
    EXPECT_EQ(erased.words[kWords - 1], i * 100 + kWords - 1) << channel;
    EXPECT_EQ(header.seq, i) << channel;
  }
}

TEST(SlotRead, ThePeekReadsWhatTheTypedReaderReadsForEveryPayloadEnd) {
  TestStack stack;
  ExpectPeekReadsWhatTheTypedReaderReads<1>(stack.name());
  ExpectPeekReadsWhatTheTypedReaderReads<2>(stack.name());
  ExpectPeekReadsWhatTheTypedReaderReads<3>(stack.name());
  ExpectPeekReadsWhatTheTypedReaderReads<4>(stack.name());
  ExpectPeekReadsWhatTheTypedReaderReads<5>(stack.name());
  ExpectPeekReadsWhatTheTypedReaderReads<6>(stack.name());
  ExpectPeekReadsWhatTheTypedReaderReads<7>(stack.name());
  ExpectPeekReadsWhatTheTypedReaderReads<8>(stack.name());
  ExpectPeekReadsWhatTheTypedReaderReads<9>(stack.name());
}

// ReadNewest(seen): nothing is copied while the newest message is the one already seen; the returned number
// tells how many were published in between.
TEST(SlotRead, ReadNewestCopiesOnlyAMessageNewerThanTheOneSeen) {
  TestStack stack;
  ipc::LatestWriter<PatternMsg> writer(stack.name(), "state");
  ipc::SharedSegment segment =
      ipc::SharedSegment::OpenOrCreate(stack.name(), ipc::LatestSpec<PatternMsg>("state"));
  const ipc::LatestLayout layout = ipc::LatestLayout::ForMessageSize(segment.header()->message_size);
  PatternMsg out{};
  EXPECT_EQ(ipc::ReadNewest(segment.body(), layout, &out, sizeof(out)), 0u);  // nothing published yet
  PatternMsg m{};
  m.Fill(1);
  writer.Publish(m, 1);
  ASSERT_EQ(ipc::ReadNewest(segment.body(), layout, &out, sizeof(out)), 1u);
  EXPECT_EQ(out.value, 1u);
  out = PatternMsg{};
  EXPECT_EQ(ipc::ReadNewest(segment.body(), layout, &out, sizeof(out), 1), 0u);
  EXPECT_EQ(out.value, 0u);  // untouched
  for (uint64_t i = 2; i <= 6; ++i) {
    m.Fill(i);
    writer.Publish(m, static_cast<int64_t>(i));
  }
  AllocationGuard guard;
  const uint64_t n = ipc::ReadNewest(segment.body(), layout, &out, sizeof(out), 1);
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(n, 6u);
  EXPECT_EQ(out.value, 6u);
  EXPECT_TRUE(out.Consistent());
  // A prefix: the header only.
  ipc::MsgHeader header{};
  ASSERT_EQ(ipc::ReadNewest(segment.body(), layout, &header, sizeof(header)), 6u);
  EXPECT_EQ(header.seq, 6u);
}

// ReadNextRing on a layout from the sizes alone delivers and counts losses exactly as RingReader<T> does.
TEST(SlotRead, TheSizeOnlyRingReadDeliversAndCountsAsTheTypedReader) {
  TestStack stack;
  constexpr uint32_t kCapacity = 8;
  ipc::RingWriter<PatternMsg> writer(stack.name(), "events", kCapacity);
  ipc::RingReader<PatternMsg> typed(stack.name(), "events", kCapacity, ipc::RingStartAt::kOldestRetained);
  ipc::SharedSegment segment =
      ipc::SharedSegment::OpenOrCreate(stack.name(), ipc::RingSpec<PatternMsg>("events", kCapacity));
  const ipc::RingLayout layout =
      ipc::RingLayout::For(segment.header()->message_size, segment.header()->capacity);
  ipc::RingCursor cursor;
  PatternMsg m{}, a{}, b{};
  for (uint64_t i = 1; i <= 3; ++i) {
    m.Fill(i);
    writer.Push(m, 0);
  }
  for (uint64_t i = 1; i <= 3; ++i) {
    ASSERT_TRUE(typed.TryRead(&a));
    ASSERT_TRUE(ipc::ReadNextRing(segment.body(), layout, &cursor, &b, sizeof(b)));
    EXPECT_EQ(std::memcmp(&a, &b, sizeof(a)), 0);
    EXPECT_EQ(b.value, i);
  }
  for (uint64_t i = 4; i <= 30; ++i) {  // the readers fall behind: 27 written, 8 retained
    m.Fill(i);
    writer.Push(m, 0);
  }
  uint64_t delivered = 0;
  while (typed.TryRead(&a)) {
    ASSERT_TRUE(ipc::ReadNextRing(segment.body(), layout, &cursor, &b, sizeof(b)));
    EXPECT_EQ(std::memcmp(&a, &b, sizeof(a)), 0);
    ++delivered;
  }
  EXPECT_FALSE(ipc::ReadNextRing(segment.body(), layout, &cursor, &b, sizeof(b)));
  EXPECT_EQ(delivered, kCapacity);
  EXPECT_EQ(cursor.lost, typed.lost());
  EXPECT_EQ(cursor.lost, 27u - kCapacity);
  EXPECT_EQ(cursor.next, typed.cursor());
}

}  // namespace
}  // namespace locomanip::test
