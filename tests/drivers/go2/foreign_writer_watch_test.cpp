// LowCmdWriterWatch and ForeignCommanderMonitor against real Cyclone DDS on loopback, in one process with two
// participants: "ours" (the driver's: a LowCmd writer and the watch) and "theirs" (a second commander).
// Claims: our own writer never counts; another participant's LowCmd writer does, named by its process, pid
// and host, and stops counting when it is deleted; endpoints that are not LowCmd writers (a LowCmd reader, a
// LowState writer) do not count; the monitor's count and callback follow.
//
// Domains 221 and 222: no other test uses them (tests/README.md lists the domains taken).
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "drivers/go2/dds_link.hpp"
#include "drivers/go2/foreign_writer_watch.hpp"

namespace locomanip::go2 {
namespace {

using namespace std::chrono_literals;

Go2DdsConfig OnDomain(uint32_t domain) {
  Go2DdsConfig c;
  c.domain_id = domain;
  c.network_interface = "lo";
  return c;
}

// Polls until `done(writers)` or about 10 s (discovery on loopback takes milliseconds; the bound is for a
// loaded machine). Returns the last result.
template <class Done>
std::vector<ForeignWriter> PollUntil(LowCmdWriterWatch& watch, Done&& done) {
  std::vector<ForeignWriter> w = watch.Poll();
  for (int i = 0; i < 500 && !done(w); ++i) {
    std::this_thread::sleep_for(20ms);
    w = watch.Poll();
  }
  return w;
}

std::string ProcessName() {
  std::ifstream comm("/proc/self/comm");
  std::string name;
  std::getline(comm, name);
  return name;
}

TEST(Go2ForeignWriterWatch, CountsAnotherParticipantsLowCmdWriterButNeverOurOwn) {
  Go2DdsParticipant ours(OnDomain(221));
  LowCmdWriter our_writer(ours);
  LowCmdWriterWatch watch(ours);
  Go2DdsParticipant theirs(OnDomain(221));
  // Endpoints that are no second commander: a LowCmd reader (the robot's side) and a LowState writer.
  LowCmdReader their_reader(theirs);
  LowStateWriter their_state(theirs);
  ASSERT_TRUE(our_writer.WaitForReaders(1, 10s)) << "discovery between the two participants";
  for (int i = 0; i < 10; ++i) our_writer.Write(CanonicalLowCmd());
  std::this_thread::sleep_for(200ms);
  EXPECT_TRUE(watch.Poll().empty()) << "our own writer or a non-writer was counted";

  {
    LowCmdWriter second(theirs);
    const auto found = PollUntil(watch, [](const auto& w) { return !w.empty(); });
    ASSERT_EQ(found.size(), 1u) << "the second LowCmd writer was not seen";
    EXPECT_EQ(found[0].pid, std::to_string(::getpid()));
    EXPECT_FALSE(found[0].host.empty());
    EXPECT_NE(ProcessName().find(found[0].process.substr(0, 8)), std::string::npos)
        << "process '" << found[0].process << "' vs /proc/self/comm '" << ProcessName() << "'";
    EXPECT_EQ(found[0].writer_guid.size(), 32u);
    const std::string text = Describe(found[0]);
    RecordProperty("described_as", text);
    EXPECT_NE(text.find("pid " + std::to_string(::getpid())), std::string::npos) << text;
    EXPECT_NE(text.find(found[0].writer_guid), std::string::npos) << text;
    // Its samples are drained and counted, not left in the cache.
    ASSERT_TRUE(second.WaitForReaders(2, 10s));
    for (int i = 0; i < 20; ++i) second.Write(CanonicalLowCmd());
    for (int i = 0; i < 250 && watch.foreign_samples() == 0; ++i) {
      std::this_thread::sleep_for(20ms);
      watch.Poll();
    }
    EXPECT_GT(watch.foreign_samples(), 0u);
  }
  EXPECT_TRUE(PollUntil(watch, [](const auto& w) { return w.empty(); }).empty())
      << "a deleted writer still counts";
}

TEST(Go2ForeignWriterWatch, TheReasonNamesTheDomainAndFitsTheHealthRecord) {
  EXPECT_EQ(ForeignCommanderReason(0), "another LowCmd publisher on domain 0: sport mode still on?");
  EXPECT_LE(ForeignCommanderReason(232).size(), 63u);  // ProcessHealth::status_text is 64 bytes with its NUL
}

TEST(Go2ForeignCommanderMonitor, CountFollowsAForeignWriterAndTheCallbackSeesEachChange) {
  Go2DdsParticipant ours(OnDomain(222));
  LowCmdWriter our_writer(ours);
  std::mutex m;
  std::vector<std::size_t> changes;  // sizes of the sets reported
  ForeignCommanderMonitor monitor(ours, 20ms, [&](const std::vector<ForeignWriter>& w) {
    std::lock_guard lock(m);
    changes.push_back(w.size());
  });
  auto wait_count = [&](uint32_t n) {
    for (int i = 0; i < 500 && monitor.count() != n; ++i) std::this_thread::sleep_for(20ms);
    return monitor.count();
  };
  const uint64_t polls = monitor.polls();
  for (int i = 0; i < 500 && monitor.polls() < polls + 2; ++i) std::this_thread::sleep_for(10ms);
  EXPECT_EQ(monitor.count(), 0u);
  Go2DdsParticipant theirs(OnDomain(222));
  {
    LowCmdWriter second(theirs);
    EXPECT_EQ(wait_count(1), 1u);
  }
  EXPECT_EQ(wait_count(0), 0u);
  std::lock_guard lock(m);
  EXPECT_EQ(changes, (std::vector<std::size_t>{1, 0}));
}

}  // namespace
}  // namespace locomanip::go2
