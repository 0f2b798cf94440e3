// The supervisor's black box (daemon/supervisor/black_box.hpp) with a real supervisor and real child
// processes on the wall clock:
//   - a critical process killed → FAULT: a complete MCAP file appears in black_box.dir, readable by the
//   recorder's
//     reader, `locomanip log info` and the replay loader, with the supervisor's and the processes' channels
//     over the last `seconds` before the fault (and after_s after it) and the fault reason in its metadata;
//   - SIGUSR1 writes one on request; `keep` bounds the files on disk; max_mb bounds the history (channels
//   that do
//     not fit are left out and named in the file).
// Nothing here asserts a duration measured on this machine beyond what the window bounds guarantee.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>

#include "daemon/runtime/clock.hpp"
#include "record/mcap_reader.hpp"
#include "stack_harness.hpp"
#include "tools/replay/recording.hpp"

namespace locomanip::test {
namespace {

namespace fs = std::filesystem;
using ipc::SafetyMode;

// Two fake periodic processes (tests/daemon/fake_process.cpp): alpha at 200 Hz, beta at 100 Hz, both
// critical.
std::string Deployment(const std::string& black_box) {
  return R"(stack: {stack}
mode: simulation
supervisor:
  rate_hz: 100
  hang_timeout_s: 1.0
  rate_grace_s: 1.0
  rate_tolerance: 0.9
  startup_timeout_s: 15
  black_box: )" +
         black_box + R"(
processes:
  - name: alpha
    executable: {test_bin}/fake_process
    rate_hz: 200
    restart: {policy: never}
  - name: beta
    executable: {test_bin}/fake_process
    rate_hz: 100
    restart: {policy: never}
)";
}

std::vector<fs::path> BlackBoxFiles(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".mcap") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

bool WaitForFiles(const fs::path& dir, std::size_t n, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    if (BlackBoxFiles(dir).size() >= n) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

struct Message {
  uint64_t log_time, publish_time;
  std::string json;
};

struct File {
  bool intact = false;
  std::vector<std::string> errors;
  std::map<std::string, record::StringMap> metadata;  // by name (the last of a name)
  std::map<std::string, std::vector<Message>> channels;
};

File Read(const fs::path& path) {
  File f;
  record::McapReader r(path.string());
  std::map<uint16_t, std::string> topics;
  r.ReadAll([&](const record::MessageView& m) {
    if (topics.empty())
      for (const auto& [id, c] : r.channels()) topics[id] = c.topic;
    f.channels[topics[m.channel_id]].push_back(Message{m.log_time, m.publish_time, std::string(m.data)});
  });
  for (const auto& md : r.metadata()) f.metadata[md.name] = md.metadata;
  f.intact = r.intact();
  f.errors = r.errors();
  return f;
}

std::string Dir(const StackHarness& h) {
  return "/tmp/locomanip_test_" + h.stack() + "/bb";
}

TEST(BlackBox, FaultWritesTheLastSecondsOfEveryChannelWithTheReason) {
  StackHarness h(Deployment("{seconds: 2, after_s: 0.5, dir: \"/tmp/locomanip_test_{stack}/bb\"}"));
  const std::string dir = Dir(h);
  fs::remove_all(dir);
  h.Start();
  ASSERT_TRUE(h.WaitFor([](const auto& s) { return s.running && s.status.mode == SafetyMode::kStandby; }, 20))
      << h.Log();
  // More history than the window: the file must hold only the last `seconds`.
  std::this_thread::sleep_for(std::chrono::milliseconds(3500));
  const pid_t beta = h.Process(h.Snapshot(), "beta")->supervised.pid;
  ASSERT_GT(beta, 0);
  const int64_t killed_ns = runtime::MonotonicNowNs();
  ASSERT_EQ(::kill(beta, SIGKILL), 0);
  ASSERT_TRUE(WaitForFiles(dir, 1, 30)) << h.Log();
  const std::vector<fs::path> files = BlackBoxFiles(dir);
  ASSERT_EQ(files.size(), 1u);
  EXPECT_EQ(files[0].filename().string().rfind("blackbox-" + h.stack() + "-", 0), 0u) << files[0];
  // The supervisor says where it wrote it (after the rename: the .mcap file is complete).
  ASSERT_TRUE(h.WaitFor(
      [&](const auto&) {
        return h.Log().find("black box written to " + files[0].string()) != std::string::npos;
      },
      10))
      << h.Log();

  const File f = Read(files[0]);
  EXPECT_TRUE(f.intact) << (f.errors.empty() ? "" : f.errors[0]);
  ASSERT_EQ(f.metadata.count("locomanip.black_box"), 1u);
  const record::StringMap& bb = f.metadata.at("locomanip.black_box");
  EXPECT_EQ(bb.at("trigger"), "fault");
  EXPECT_NE(bb.at("reason").find("beta killed by signal 9"), std::string::npos) << bb.at("reason");
  const int64_t trigger = std::stoll(bb.at("trigger_monotonic_ns"));
  EXPECT_GE(trigger, killed_ns);
  EXPECT_EQ(f.metadata.count("locomanip.config_file"), 1u);
  EXPECT_EQ(f.metadata.at("locomanip.deployment").at("clock"), "wall");

  // Every channel of the stack that has a field table, the supervisor's own included.
  for (const char* ch :
       {"supervisor.status", "supervisor.processes", "health.supervisor", "health.alpha", "health.beta"}) {
    ASSERT_TRUE(f.channels.count(ch)) << ch << " not in the black box";
    EXPECT_FALSE(f.channels.at(ch).empty()) << ch;
  }
  EXPECT_NE(bb.at("not_recorded.supervisor.requests").find("mailbox"), std::string::npos)
      << bb.at("not_recorded.supervisor.requests");

  // The window: every message was read within [trigger - 2 s, trigger + 0.5 s] (the history held 5.5 s), and
  // the 100 Hz status covers it from near its start (only a supervisor stalled for a whole second would miss
  // that).
  const int64_t from = trigger - 2'000'000'000, to = trigger + 500'000'000;
  for (const auto& [ch, msgs] : f.channels) {
    for (const auto& m : msgs) {
      EXPECT_GE(static_cast<int64_t>(m.publish_time), from) << ch;
      EXPECT_LE(static_cast<int64_t>(m.publish_time), to) << ch;
    }
  }
  const auto& status = f.channels.at("supervisor.status");
  EXPECT_LE(static_cast<int64_t>(status.front().publish_time), trigger - 1'000'000'000);
  EXPECT_GT(static_cast<int64_t>(status.back().publish_time), trigger);
  // Wall clock: the stack's stamps (log_time) are CLOCK_MONOTONIC too, a publication at most as old as its
  // read.
  EXPECT_LE(status.front().log_time, status.front().publish_time);
  // The status timeline goes from healthy to the fault, and beta's last health record is the killed
  // process's.
  EXPECT_NE(status.front().json.find("\"reason\":\"all processes running\""), std::string::npos)
      << status.front().json;
  EXPECT_NE(status.back().json.find("beta killed by signal 9"), std::string::npos) << status.back().json;
  EXPECT_NE(f.channels.at("health.beta").back().json.find("\"pid\":" + std::to_string(beta) + ","),
            std::string::npos);

  // The tools read it: log info (exit 0, intact) and the replay's loader (raw messages back from the JSON).
  const auto info = RunShell(BinDir() + "/locomanip log info " + files[0].string());
  EXPECT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("black box fault: beta killed by signal 9"), std::string::npos) << info.output;
  const replay::Recording rec = replay::LoadRecording(files[0].string());
  EXPECT_EQ(rec.channels.at("supervisor.status").messages.size(), status.size());
  EXPECT_EQ(rec.channels.at("health.alpha").writer, "alpha");
}

TEST(BlackBox, Sigusr1WritesOnRequestKeepBoundsTheFilesAndMaxMbTheHistory) {
  // max_mb 1: the supervisor's status and process table (2.2 KB a message, 252 slots) and a few health
  // records fit, not every channel.
  StackHarness h(
      Deployment("{seconds: 2, after_s: 0, keep: 1, max_mb: 1, dir: \"/tmp/locomanip_test_{stack}/bb\"}"));
  const std::string dir = Dir(h);
  fs::remove_all(dir);
  h.Start();
  ASSERT_TRUE(h.WaitFor([](const auto& s) { return s.running && s.status.mode == SafetyMode::kStandby; }, 20))
      << h.Log();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // a rescan (1 s) has attached every channel
  ASSERT_EQ(::kill(h.pid(), SIGUSR1), 0);
  ASSERT_TRUE(WaitForFiles(dir, 1, 30)) << h.Log();
  const fs::path first = BlackBoxFiles(dir).at(0);
  const File f = Read(first);
  EXPECT_TRUE(f.intact);
  const record::StringMap& bb = f.metadata.at("locomanip.black_box");
  EXPECT_EQ(bb.at("trigger"), "request");
  EXPECT_NE(bb.at("reason").find("SIGUSR1"), std::string::npos);
  EXPECT_LE(std::stod(bb.at("reserved_bytes")), 1e6);
  bool bounded = false;
  for (const auto& [k, v] : bb)
    bounded |= k.rfind("not_recorded.", 0) == 0 && v.find("memory bound") != std::string::npos;
  EXPECT_TRUE(bounded) << "max_mb 1 cannot hold every channel: one must be named as left out";
  EXPECT_FALSE(f.channels.empty()) << "the channels attached first (directory order) are kept";
  // The mode did not change: no fault, no dump but the requested one.
  EXPECT_EQ(h.Snapshot().status.mode, SafetyMode::kStandby);

  // A second request: keep 1 leaves only the newest file.
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // file names have ms resolution; be distinct
  ASSERT_EQ(::kill(h.pid(), SIGUSR1), 0);
  ASSERT_TRUE(h.WaitFor(
      [&](const auto&) {
        const auto files = BlackBoxFiles(dir);
        return files.size() == 1 && files[0] != first;
      },
      30))
      << h.Log();
  EXPECT_EQ(h.Stop(), 0);
}

}  // namespace
}  // namespace locomanip::test
