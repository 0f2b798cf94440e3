// Claims about the DDS link in one process (two participants on a loopback domain, so samples go through
// Cyclone's delivery path and serialisation): what a writer sends arrives sealed and intact; malformed frames
// are counted per kind and never reach the caller; LowState tick gaps are counted; the waitset wait times out
// and can be woken; and what Cyclone itself does with peers that use the Unitree type name with another
// layout.
#include <dds/ddsi/ddsi_serdata.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>
#include <vector>

#include "drivers/go2/crc.hpp"
#include "drivers/go2/dds_link.hpp"
#include "go2_test_util.hpp"
#include "impostor.hpp"

namespace locomanip::go2 {
namespace {

using namespace std::chrono_literals;

Go2DdsConfig Loopback(uint32_t domain) {
  Go2DdsConfig c = Go2DdsConfig::Simulator();
  c.domain_id = domain;
  return c;
}

// Drains `reader` until `taken` samples have been taken in total, or 5 s pass.
template <class Reader, class F>
void DrainUntil(Reader& reader, uint64_t taken, F&& on_sample) {
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (reader.counters().taken < taken && std::chrono::steady_clock::now() < deadline) {
    reader.WaitForData(100ms);
    reader.TakeEach(on_sample);
  }
}

TEST(Go2Link, SdkStyleConfigXmlNamesTheInterfaceAndDomain) {
  const std::string xml = BuildCycloneConfigXml(Go2DdsConfig::Robot("enp3s0"));
  EXPECT_NE(xml.find("<Domain id=\"any\">"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<NetworkInterface name=\"enp3s0\" priority=\"default\" multicast=\"default\"/>"),
            std::string::npos)
      << xml;
  EXPECT_EQ(Go2DdsConfig::Robot("enp3s0").domain_id, 0u);
  EXPECT_EQ(Go2DdsConfig::Simulator().domain_id, 1u);
  EXPECT_EQ(Go2DdsConfig::Simulator().network_interface, "lo");
  Go2DdsConfig any = Go2DdsConfig::Simulator();
  any.network_interface.clear();
  EXPECT_NE(BuildCycloneConfigXml(any).find("autodetermine=\"true\""), std::string::npos);
  Go2DdsConfig hostile = Go2DdsConfig::Simulator();
  hostile.network_interface = "a\"b<c";
  EXPECT_NE(BuildCycloneConfigXml(hostile).find("name=\"a&quot;b&lt;c\""), std::string::npos);
}

TEST(Go2Link, ParticipantsShareADomainButRejectAConflictingConfig) {
  Go2DdsParticipant a(Loopback(50));
  Go2DdsParticipant b(Loopback(50));
  EXPECT_TRUE(a.owns_domain_config());
  EXPECT_TRUE(b.owns_domain_config());
  Go2DdsConfig other = Loopback(50);
  other.max_auto_participant_index = 20;
  EXPECT_THROW(Go2DdsParticipant c(other), std::runtime_error);
  Go2DdsConfig bad = Loopback(51);
  bad.network_interface = "no-such-nic0";
  EXPECT_THROW(Go2DdsParticipant d(bad), std::runtime_error);
}

TEST(Go2Link, WrittenCommandsArriveSealedAndIntact) {
  Go2DdsParticipant sim(Loopback(52));
  Go2DdsParticipant driver(Loopback(52));
  LowCmdReader reader(sim);
  LowCmdWriter writer(driver);
  ASSERT_TRUE(writer.WaitForReaders(1, 5s));
  constexpr int kN = 40;
  std::vector<LowCmdImage> sent;
  for (int i = 0; i < kN; ++i) {
    LowCmdImage cmd = test::RandomLowCmd(static_cast<uint32_t>(100 + i));
    ASSERT_TRUE(writer.Write(cmd));
    StampHead(&cmd);
    StampCrc(&cmd);
    sent.push_back(cmd);
    std::vector<LowCmdImage> got;
    DrainUntil(reader, static_cast<uint64_t>(i + 1), [&](const LowCmdImage& c) { got.push_back(c); });
    ASSERT_EQ(got.size(), 1u) << "sample " << i;
    EXPECT_TRUE(test::SameBytes(got[0], cmd)) << "sample " << i;
  }
  EXPECT_EQ(writer.written(), static_cast<uint64_t>(kN));
  EXPECT_EQ(writer.write_errors(), 0u);
  EXPECT_EQ(reader.counters().accepted, static_cast<uint64_t>(kN));
  EXPECT_EQ(reader.counters().taken, static_cast<uint64_t>(kN));
}

TEST(Go2Link, MalformedCommandsAreCountedPerKindAndNeverDelivered) {
  Go2DdsParticipant sim(Loopback(53));
  Go2DdsParticipant driver(Loopback(53));
  ReaderOptions opt;
  opt.history_depth = 256;
  LowCmdReader reader(sim, opt);
  LowCmdWriter good(driver);
  LowCmdWriter injector(driver);  // a second writer of the same topic, sending frames as given
  ASSERT_TRUE(reader.WaitForWriters(2, 5s));
  ASSERT_TRUE(injector.WaitForReaders(1, 5s));

  // Every good frame carries its index in `reserve`; every bad one 0xBAD.
  uint32_t good_sent = 0, bad_crc = 0, bad_head = 0, bad_level = 0, non_finite = 0;
  for (uint32_t i = 0; i < 30; ++i) {
    LowCmdImage cmd = test::RandomLowCmd(i);
    cmd.reserve = i;
    ASSERT_TRUE(good.Write(cmd));
    ++good_sent;

    LowCmdImage bad = test::RandomLowCmd(1000 + i);
    bad.reserve = 0xBAD;
    StampHead(&bad);
    switch (i % 5) {
      case 0:  // wrong CRC
        StampCrc(&bad);
        bad.crc ^= 0x00010000u;
        ++bad_crc;
        break;
      case 1:  // wrong head bytes, CRC computed over them
        bad.head[0] = 0xAA;
        StampCrc(&bad);
        ++bad_head;
        break;
      case 2:  // high-level frame
        bad.level_flag = kLevelHigh;
        StampCrc(&bad);
        ++bad_level;
        break;
      case 3:  // NaN in a gain
        bad.motor_cmd[RL_2].kp = std::numeric_limits<float>::quiet_NaN();
        StampCrc(&bad);
        ++non_finite;
        break;
      case 4:  // Inf in a torque, and never sealed at all
        bad.motor_cmd[FR_0].tau = std::numeric_limits<float>::infinity();
        bad.crc = 0;
        ++bad_crc;
        break;
    }
    ASSERT_TRUE(injector.WriteUnchecked(bad));
  }
  std::vector<uint32_t> delivered;
  DrainUntil(reader, 60, [&](const LowCmdImage& c) { delivered.push_back(c.reserve); });

  const WireCounters& n = reader.counters();
  EXPECT_EQ(n.taken, 60u);
  EXPECT_EQ(n.accepted, good_sent);
  EXPECT_EQ(n.bad_crc, bad_crc);
  EXPECT_EQ(n.bad_head, bad_head);
  EXPECT_EQ(n.bad_level_flag, bad_level);
  EXPECT_EQ(n.non_finite, non_finite);
  EXPECT_EQ(n.accepted + n.bad_crc + n.bad_head + n.bad_level_flag + n.non_finite, n.taken);
  ASSERT_EQ(delivered.size(), good_sent);
  for (uint32_t i = 0; i < good_sent; ++i) EXPECT_EQ(delivered[i], i) << "good frames arrive in order";
}

TEST(Go2Link, LowStateTickGapsAndRegressionsAreCounted) {
  Go2DdsParticipant sim(Loopback(54));
  Go2DdsParticipant driver(Loopback(54));
  ReaderOptions opt = DefaultReaderOptions<LowStateImage>();
  opt.history_depth = 64;
  LowStateReader reader(driver, opt);
  LowStateWriter writer(sim);
  ASSERT_TRUE(writer.WaitForReaders(1, 5s));
  const uint32_t ticks[] = {1, 2, 3, 5, 6, 10, 10, 9, 0xFFFFFFFFu, 0, 1};
  for (uint32_t t : ticks) {
    LowStateImage s = test::RandomLowState(t);
    s.tick = t;
    ASSERT_TRUE(writer.Write(s));
  }
  std::vector<uint32_t> seen;
  DrainUntil(reader, std::size(ticks), [&](const LowStateImage& s) { seen.push_back(s.tick); });
  ASSERT_EQ(seen.size(), std::size(ticks));
  const WireCounters& n = reader.counters();
  // 3->5 misses one, 6->10 misses three; 10->10 and 10->9 go backwards; 9->0xFFFFFFFF is a huge forward jump
  // that reads as backwards modulo 2^32 (as it should: a restart); 0xFFFFFFFF->0->1 wraps cleanly.
  EXPECT_EQ(n.tick_gaps, 2u);
  EXPECT_EQ(n.ticks_missing, 4u);
  EXPECT_EQ(n.tick_backwards, 3u);
}

TEST(Go2Link, ATickStepOfTheStreamsRateIsNotAGap) {
  // A robot publishing LowState at 500 Hz advances its millisecond tick by 2 per sample: with the step taken from
  // the rate that is no gap, while a lost sample still is one.
  EXPECT_EQ(TickStepForRate(1000), 1u);
  EXPECT_EQ(TickStepForRate(2000), 1u);
  EXPECT_EQ(TickStepForRate(500), 2u);
  EXPECT_EQ(TickStepForRate(300), 4u);  // steps of 3 and 4 alternate
  EXPECT_EQ(TickStepForRate(0), 1u);
  Go2DdsParticipant sim(Loopback(58));
  Go2DdsParticipant driver(Loopback(58));
  ReaderOptions opt = DefaultReaderOptions<LowStateImage>();
  opt.history_depth = 64;
  opt.tick_step = TickStepForRate(500);
  LowStateReader reader(driver, opt);
  LowStateWriter writer(sim);
  ASSERT_TRUE(writer.WaitForReaders(1, 5s));
  const uint32_t ticks[] = {2, 4, 6, 8, 12, 14};  // 8 -> 12: the sample of tick 10 is lost
  for (uint32_t t : ticks) {
    LowStateImage s = test::RandomLowState(t);
    s.tick = t;
    ASSERT_TRUE(writer.Write(s));
  }
  DrainUntil(reader, std::size(ticks), [](const LowStateImage&) {});
  EXPECT_EQ(reader.counters().tick_gaps, 1u);
  EXPECT_EQ(reader.counters().ticks_missing, 1u);
  EXPECT_EQ(reader.counters().tick_backwards, 0u);
}

TEST(Go2Link, LowStateReaderByDefaultIgnoresHeadButChecksCrcAndFiniteness) {
  Go2DdsParticipant sim(Loopback(55));
  Go2DdsParticipant driver(Loopback(55));
  LowStateReader reader(driver);
  LowStateWriter writer(sim);
  ASSERT_TRUE(writer.WaitForReaders(1, 5s));
  LowStateImage s = test::RandomLowState(1);  // random head and level_flag
  StampCrc(&s);
  ASSERT_TRUE(writer.WriteUnchecked(s));
  s.motor_state[3].dq = std::numeric_limits<float>::quiet_NaN();
  StampCrc(&s);
  ASSERT_TRUE(writer.WriteUnchecked(s));
  s.crc ^= 1;
  ASSERT_TRUE(writer.WriteUnchecked(s));
  DrainUntil(reader, 3, [](const LowStateImage&) {});
  EXPECT_EQ(reader.counters().accepted, 1u);
  EXPECT_EQ(reader.counters().non_finite, 1u);
  EXPECT_EQ(reader.counters().bad_crc, 1u);
}

TEST(Go2Link, TakeLatestReturnsTheNewestAndCountsTheOvertaken) {
  Go2DdsParticipant sim(Loopback(56));
  Go2DdsParticipant driver(Loopback(56));
  LowStateReader reader(driver);  // depth 8
  LowStateWriter writer(sim);
  ASSERT_TRUE(writer.WaitForReaders(1, 5s));
  LowStateImage out{};
  EXPECT_FALSE(reader.TakeLatest(&out));
  for (uint32_t t = 1; t <= 5; ++t) {
    LowStateImage s{};
    s.tick = t;
    ASSERT_TRUE(writer.Write(s));
  }
  ASSERT_TRUE(reader.WaitForData(5s));
  // Local delivery is synchronous, so all five are in the cache by now.
  ASSERT_TRUE(reader.TakeLatest(&out));
  EXPECT_EQ(out.tick, 5u);
  EXPECT_EQ(reader.counters().accepted, 5u);
  EXPECT_EQ(reader.counters().superseded, 4u);
  EXPECT_FALSE(reader.TakeLatest(&out));
  // More than the history depth between two takes: the oldest are overwritten in the cache, which the tick
  // counters reveal.
  for (uint32_t t = 6; t <= 25; ++t) {
    LowStateImage s{};
    s.tick = t;
    ASSERT_TRUE(writer.Write(s));
  }
  ASSERT_TRUE(reader.TakeLatest(&out));
  EXPECT_EQ(out.tick, 25u);
  EXPECT_EQ(reader.counters().accepted, 5u + 8u);
  EXPECT_EQ(reader.counters().tick_gaps, 1u);
  EXPECT_EQ(reader.counters().ticks_missing, 12u);
}

TEST(Go2Link, WaitForDataTimesOutWithoutTrafficAndWakeInterruptsIt) {
  Go2DdsParticipant pp(Loopback(57));
  LowCmdReader reader(pp);
  EXPECT_FALSE(reader.WaitForData(20ms));
  const auto t0 = std::chrono::steady_clock::now();
  std::thread waker([&] {
    std::this_thread::sleep_for(50ms);
    reader.Wake();
  });
  EXPECT_FALSE(reader.WaitForData(30s));
  waker.join();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 20s) << "Wake() must end the wait long before its timeout";
  EXPECT_FALSE(reader.WaitForData(1ms)) << "the wake-up is consumed";
}

TEST(Go2Link, TruncatedCdrOfTheRealTypeCannotEvenBeBuiltForSending) {
  // The only way to put arbitrary bytes on the wire with our type is dds_writecdr with a serdata built from
  // them. Cyclone validates the CDR while building it: anything but the full 4 + 808 bytes is refused, as is
  // an unknown encapsulation kind.
  Go2DdsParticipant sim(Loopback(67));
  Go2DdsParticipant driver(Loopback(67));
  LowCmdReader reader(sim);
  LowCmdWriter writer(driver);
  ASSERT_TRUE(writer.WaitForReaders(1, 5s));
  ASSERT_TRUE(writer.Write(CanonicalLowCmd()));
  ASSERT_TRUE(reader.WaitForData(5s));
  struct ddsi_serdata* sd = nullptr;
  dds_sample_info_t info;
  ASSERT_EQ(dds_takecdr(reader.handle(), &sd, 1, &info, DDS_ANY_STATE), 1);
  std::vector<unsigned char> bytes(ddsi_serdata_size(sd));
  ddsi_serdata_to_ser(sd, 0, bytes.size(), bytes.data());
  auto build = [&](std::vector<unsigned char> b, std::size_t len) {
    ddsrt_iovec_t iov;
    iov.iov_base = b.data();
    iov.iov_len = static_cast<decltype(iov.iov_len)>(len);
    struct ddsi_serdata* made = ddsi_serdata_from_ser_iov(sd->type, SDK_DATA, 1, &iov, len);
    const bool ok = made != nullptr;
    if (made) ddsi_serdata_unref(made);
    return ok;
  };
  EXPECT_TRUE(build(bytes, 812)) << "the intact sample";
  for (std::size_t len : {811u, 808u, 400u, 12u, 4u}) EXPECT_FALSE(build(bytes, len)) << len << " bytes";
  std::vector<unsigned char> bad_encapsulation = bytes;
  bad_encapsulation[1] = 0x55;
  EXPECT_FALSE(build(bad_encapsulation, bad_encapsulation.size()));
  ddsi_serdata_unref(sd);
}

// What Cyclone does with a writer that publishes rt/lowcmd under the Unitree type name but with another
// layout.
struct ImpostorOutcome {
  uint32_t matched = 0;
  WireCounters counters;
};

ImpostorOutcome RunImpostor(uint32_t domain, test::Impostor kind) {
  Go2DdsParticipant sim(Loopback(domain));
  Go2DdsParticipant rogue(Loopback(domain));
  ReaderOptions opt;
  opt.history_depth = 64;
  LowCmdReader reader(sim, opt);
  const dds_entity_t topic =
      dds_create_topic(rogue.handle(), test::ImpostorDescriptor(kind), kTopicLowCmd, nullptr, nullptr);
  EXPECT_GT(topic, 0) << dds_strretcode(topic);
  const dds_entity_t writer = dds_create_writer(rogue.handle(), topic, nullptr, nullptr);
  EXPECT_GT(writer, 0) << dds_strretcode(writer);
  reader.WaitForWriters(1, 1s);
  ImpostorOutcome out;
  out.matched = reader.matched_writers();
  for (uint32_t i = 0; i < 10; ++i) {
    test::ImpostorSample s = test::MakeImpostorSample(kind, i);
    EXPECT_EQ(dds_write(writer, &s), DDS_RETCODE_OK);
  }
  for (int i = 0; i < 5; ++i) {
    reader.WaitForData(50ms);
    reader.TakeEach([](const LowCmdImage&) {});
  }
  out.counters = reader.counters();
  dds_delete(writer);
  dds_delete(topic);
  return out;
}

TEST(Go2Link, ShorterLayoutWithTypeInformationNeverMatches) {
  // Both sides carry XTypes type information; the minimal types are not assignable (a @final struct with
  // other members), so Cyclone refuses the match and nothing is ever delivered.
  const ImpostorOutcome r = RunImpostor(58, test::Impostor::kShortTyped);
  EXPECT_EQ(r.matched, 0u);
  EXPECT_EQ(r.counters.taken, 0u);
}

TEST(Go2Link, ShorterLayoutWithoutTypeInformationIsDroppedByCyclone) {
  // Without type information the match is by type name alone; each 8-byte payload then fails Cyclone's
  // deserialisation check on the reader side and is discarded before it reaches the cache.
  const ImpostorOutcome r = RunImpostor(59, test::Impostor::kShortUntyped);
  EXPECT_EQ(r.matched, 1u);
  EXPECT_EQ(r.counters.taken, 0u);
}

TEST(Go2Link, GarbageOfTheRightSizeIsCaughtByTheCrc) {
  // 808 arbitrary bytes deserialise as a LowCmd_ (every byte pattern is a valid octet/uint/float), so only
  // our frame checks stand between them and the robot.
  const ImpostorOutcome r = RunImpostor(60, test::Impostor::kRawUntyped);
  EXPECT_EQ(r.matched, 1u);
  EXPECT_EQ(r.counters.taken, 10u);
  EXPECT_EQ(r.counters.accepted, 0u);
  EXPECT_EQ(r.counters.bad_crc + r.counters.non_finite + r.counters.bad_head, 10u);
}

}  // namespace
}  // namespace locomanip::go2
