// Claims about the link between two real processes over Cyclone DDS on loopback (UDP through the kernel, not
// Cyclone's in-process shortcut): a 500 Hz command stream answered sample for sample by go2_dds_echo arrives
// in order and intact, and with reliable QoS (histories deeper than anything in flight) without any loss;
// malformed frames from another process are counted per kind and dropped; and impostor layouts are refused by
// Cyclone or caught by the CRC. Only what holds under any scheduling is asserted; rates, round-trip times and
// best-effort loss are printed (platform.md: hypervisor outliers of several ms; tests/README.md).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "drivers/go2/dds_link.hpp"

namespace locomanip::go2 {
namespace {

using namespace std::chrono_literals;

Go2DdsConfig Loopback(uint32_t domain) {
  Go2DdsConfig c = Go2DdsConfig::Simulator();
  c.domain_id = domain;
  return c;
}

int64_t NowNs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// A child process running go2_dds_echo with its stdout on a pipe.
class Helper {
 public:
  explicit Helper(std::vector<std::string> args) {
    int fds[2];
    if (pipe(fds) != 0) return;
    std::vector<char*> argv;
    static std::string path = GO2_DDS_ECHO_PATH;
    argv.push_back(path.data());
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_ = fork();
    if (pid_ == 0) {
      dup2(fds[1], STDOUT_FILENO);
      close(fds[0]);
      close(fds[1]);
      execv(path.c_str(), argv.data());
      _exit(127);
    }
    close(fds[1]);
    out_fd_ = fds[0];
  }
  ~Helper() {
    if (pid_ > 0 && !reaped_ && !exited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    if (out_fd_ >= 0) close(out_fd_);
  }
  bool started() const { return pid_ > 0; }
  // True once the child has exited (it is then reaped by Wait()).
  bool Exited() {
    if (exited_) return true;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      exited_ = true;
      status_ = status;
    }
    return exited_;
  }
  void Terminate() {
    if (pid_ > 0) kill(pid_, SIGTERM);
  }
  // Waits up to `timeout` for the child to exit; returns its exit status or -1 (then kills it).
  int Wait(std::chrono::seconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    int status = status_;
    while (!exited_) {
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_) break;
      if (std::chrono::steady_clock::now() > deadline) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &status, 0);
        reaped_ = true;
        return -1;
      }
      std::this_thread::sleep_for(10ms);
    }
    reaped_ = true;
    char buf[4096];
    ssize_t n;
    while ((n = read(out_fd_, buf, sizeof buf)) > 0) output_.append(buf, static_cast<size_t>(n));
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  const std::string& output() const { return output_; }
  // key=value pairs of the last line.
  std::map<std::string, uint64_t> Values() const {
    std::map<std::string, uint64_t> v;
    std::istringstream in(output_);
    std::string tok;
    while (in >> tok) {
      const auto eq = tok.find('=');
      if (eq != std::string::npos) v[tok.substr(0, eq)] = std::stoull(tok.substr(eq + 1));
    }
    return v;
  }

 private:
  pid_t pid_ = -1;
  int out_fd_ = -1;
  bool reaped_ = false;
  bool exited_ = false;
  int status_ = 0;
  std::string output_;
};

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(p * static_cast<double>(v.size() - 1))];
}

struct RoundTripCase {
  const char* name;
  uint32_t domain;
  bool reliable;
};

void PrintTo(const RoundTripCase& c, std::ostream* os) {
  *os << c.name;
}

// Puts the send time into the command's sn words (the echo copies them back).
void StampNow(LowCmdImage* c) {
  const uint64_t now = static_cast<uint64_t>(NowNs());
  c->sn[0] = static_cast<uint32_t>(now);
  c->sn[1] = static_cast<uint32_t>(now >> 32);
}

// Sequence numbers (LowCmd reserve) at or above this mark the warm-up commands.
constexpr uint32_t kWarmUp = 1'000'000;
constexpr uint32_t kCount = 1250;  // commands of the measured stream

// Receiver thread: blocks on the waitset, takes every LowState. Warm-up echoes (reserve >= kWarmUp) prove
// that both directions are matched at both ends before the measured stream starts (instead of a sleep).
// Stopped whatever assertion returns early.
class EchoReceiver {
 public:
  explicit EchoReceiver(LowStateReader& reader) : reader_(reader) {
    echoed_seq_.reserve(4096);
    rtt_us_.reserve(4096);
    thread_ = std::thread([this] { Run(); });
  }
  ~EchoReceiver() { Stop(); }
  void Stop() {
    stop_ = true;
    reader_.Wake();
    if (thread_.joinable()) thread_.join();
  }
  uint32_t warm_up_echoes() const { return warm_up_echoes_.load(); }
  uint32_t stream_echoes() const { return stream_echoes_.load(); }
  // After Stop():
  const std::vector<uint32_t>& echoed_seq() const { return echoed_seq_; }  // in arrival order
  const std::vector<double>& rtt_us() const { return rtt_us_; }
  uint32_t content_mismatches() const { return content_mismatches_; }

 private:
  void Run() {
    while (!stop_.load()) {
      if (!reader_.WaitForData(100ms)) continue;
      const int64_t now = NowNs();
      reader_.TakeEach([&](const LowStateImage& s) {
        if (s.reserve >= kWarmUp) {
          ++warm_up_echoes_;
          return;
        }
        echoed_seq_.push_back(s.reserve);
        if (s.motor_state[FR_1].q != static_cast<float>(s.reserve)) ++content_mismatches_;
        const int64_t sent = static_cast<int64_t>(static_cast<uint64_t>(s.sn[0]) | (uint64_t{s.sn[1]} << 32));
        rtt_us_.push_back(static_cast<double>(now - sent) * 1e-3);
        ++stream_echoes_;
      });
    }
  }

  LowStateReader& reader_;
  std::atomic<bool> stop_{false};
  std::atomic<uint32_t> warm_up_echoes_{0}, stream_echoes_{0};
  std::vector<uint32_t> echoed_seq_;
  std::vector<double> rtt_us_;
  uint32_t content_mismatches_ = 0;
  std::thread thread_;
};

// Warm-up commands every 10 ms until one is echoed (a hang bound of 60 s). Returns how many were sent.
uint32_t WarmUp(LowCmdWriter& writer, const EchoReceiver& rx, LowCmdImage* cmd) {
  uint32_t warm_ups = 0;
  const auto warm_up_deadline = std::chrono::steady_clock::now() + 60s;  // a hang bound
  while (rx.warm_up_echoes() == 0 && std::chrono::steady_clock::now() < warm_up_deadline) {
    cmd->reserve = kWarmUp + warm_ups++;
    StampNow(cmd);
    writer.Write(*cmd);
    std::this_thread::sleep_for(10ms);
  }
  return warm_ups;
}

// The measured stream: which commands the writer accepted, and how long sending took.
struct Stream {
  std::vector<bool> written = std::vector<bool>(kCount, false);
  uint32_t writes_ok = 0;
  double send_seconds = 0;
};

// 500 Hz for 2.5 s on an absolute-time sleep (catches up after a late wake-up instead of drifting); command i
// carries i in reserve and as motor FR_1's q.
Stream SendStream(LowCmdWriter& writer, LowCmdImage* cmd) {
  Stream s;
  constexpr int64_t kPeriodNs = 2'000'000;
  timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  const int64_t t_start = NowNs();
  for (uint32_t i = 0; i < kCount; ++i) {
    next.tv_nsec += kPeriodNs;
    while (next.tv_nsec >= 1'000'000'000) {
      next.tv_nsec -= 1'000'000'000;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    cmd->reserve = i;
    cmd->motor_cmd[FR_1].q = static_cast<float>(i);
    StampNow(cmd);
    if (writer.Write(*cmd)) {
      s.written[i] = true;
      ++s.writes_ok;
    }
  }
  s.send_seconds = static_cast<double>(NowNs() - t_start) * 1e-9;
  return s;
}

// The rate and the round-trip times: benchmark figures, printed and recorded as properties, never asserted.
void ReportRoundTrips(const RoundTripCase& tc, uint32_t warm_ups, const Stream& s, const EchoReceiver& rx,
                      std::map<std::string, uint64_t>& e, const WireCounters& c) {
  const std::vector<double>& rtt_us = rx.rtt_us();
  const uint64_t lost_total = kCount - rx.echoed_seq().size();
  std::printf(
      "[%s] %u warm-up command(s); sent %u LowCmd in %.3f s (%.1f Hz), %u accepted by the writer; echo "
      "accepted "
      "%llu (warm-ups included); stream echoes %zu (lost end-to-end %llu), tick gaps %llu (missing %llu), "
      "dds_sample_lost %llu, echo write errors %llu\n"
      "[%s] round trip us: p50 %.0f  p90 %.0f  p99 %.0f  max %.0f\n",
      tc.name, warm_ups, kCount, s.send_seconds, kCount / s.send_seconds, s.writes_ok,
      static_cast<unsigned long long>(e["accepted"]), rx.echoed_seq().size(),
      static_cast<unsigned long long>(lost_total), static_cast<unsigned long long>(c.tick_gaps),
      static_cast<unsigned long long>(c.ticks_missing), static_cast<unsigned long long>(c.dds_sample_lost),
      static_cast<unsigned long long>(e["write_errors"]), tc.name, Percentile(rtt_us, 0.5),
      Percentile(rtt_us, 0.9), Percentile(rtt_us, 0.99), Percentile(rtt_us, 1.0));
  ::testing::Test::RecordProperty("send_hz", std::to_string(kCount / s.send_seconds));
  ::testing::Test::RecordProperty("lost_end_to_end", std::to_string(lost_total));
  ::testing::Test::RecordProperty("rtt_p50_us", std::to_string(Percentile(rtt_us, 0.5)));
  ::testing::Test::RecordProperty("rtt_p99_us", std::to_string(Percentile(rtt_us, 0.99)));
}

class Go2TwoProcess : public ::testing::TestWithParam<RoundTripCase> {};

// A reliable path with histories deeper than anything ever in flight loses nothing, whatever the scheduling:
// every command the writer accepted is echoed, every echo arrives, in order. With best-effort QoS a process
// descheduled for a few ms under load (platform.md; a loaded CI run lost 14 %) drops samples by design, so
// for it only the structural claims hold: what arrives is in sending order, once each, intact. The rate and
// the round-trip times are benchmark figures: printed and recorded as properties, never asserted.
TEST_P(Go2TwoProcess, CommandStreamIsEchoedInOrderIntactAndLosslessOverReliableQos) {
  const RoundTripCase& tc = GetParam();
  // Deep enough for every sample of the run (1250 commands + the warm-up) to wait in a history: only a stall
  // of seconds, a hang, could overwrite one. Reliable writes wait for room (back-pressure) instead of
  // failing.
  constexpr uint32_t kDeep = 1024;
  Go2DdsParticipant pp(Loopback(tc.domain));
  ReaderOptions ropt = DefaultReaderOptions<LowStateImage>();
  ropt.checks.head_and_level = true;  // go2_dds_echo stamps FE EF / LOWLEVEL
  WriterOptions wopt;
  if (tc.reliable) {
    ropt.reliability = Reliability::kReliable;
    ropt.history_depth = kDeep;
    wopt.history_depth = kDeep;
    wopt.max_blocking = std::chrono::seconds(2);
  }
  LowStateReader reader(pp, ropt);
  LowCmdWriter writer(pp, wopt);

  std::vector<std::string> args = {"--domain", std::to_string(tc.domain), "--seconds", "120"};
  if (tc.reliable) args.insert(args.end(), {"--reliable", "--history", std::to_string(kDeep)});
  Helper echo(args);
  ASSERT_TRUE(echo.started());
  ASSERT_TRUE(writer.WaitForReaders(1, 30s)) << "echo's LowCmd reader never matched";
  ASSERT_TRUE(reader.WaitForWriters(1, 30s)) << "echo's LowState writer never matched";

  EchoReceiver rx(reader);
  LowCmdImage cmd = CanonicalLowCmd();
  const uint32_t warm_ups = WarmUp(writer, rx, &cmd);
  ASSERT_GT(rx.warm_up_echoes(), 0u) << "no round trip within 60 s";
  const Stream s = SendStream(writer, &cmd);
  // Reliable: wait for every echo (a hang bound of 60 s). Best effort: stragglers.
  if (tc.reliable) {
    const auto deadline = std::chrono::steady_clock::now() + 60s;
    while (rx.stream_echoes() < s.writes_ok && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(10ms);
  } else {
    std::this_thread::sleep_for(500ms);
  }
  rx.Stop();
  echo.Terminate();
  ASSERT_EQ(echo.Wait(30s), 0) << echo.output();
  auto e = echo.Values();

  const WireCounters& c = reader.counters();
  const std::vector<uint32_t>& echoed_seq = rx.echoed_seq();
  const bool in_order = std::is_sorted(echoed_seq.begin(), echoed_seq.end()) &&
                        std::adjacent_find(echoed_seq.begin(), echoed_seq.end()) == echoed_seq.end();
  bool only_written = true;
  for (uint32_t seq : echoed_seq) only_written = only_written && seq < kCount && s.written[seq];
  ReportRoundTrips(tc, warm_ups, s, rx, e, c);

  // Nothing malformed in either direction.
  EXPECT_EQ(e["bad_crc"] + e["bad_head"] + e["bad_level_flag"] + e["non_finite"], 0u) << echo.output();
  EXPECT_EQ(c.bad_crc + c.bad_head + c.bad_level_flag + c.non_finite, 0u);
  EXPECT_EQ(c.tick_backwards, 0u);
  // Every accepted state is the echo of a distinct command the writer accepted, in sending order, intact.
  EXPECT_EQ(echoed_seq.size() + rx.warm_up_echoes(), c.accepted);
  EXPECT_TRUE(in_order);
  EXPECT_TRUE(only_written);
  EXPECT_EQ(rx.content_mismatches(), 0u);
  EXPECT_LE(e["accepted"], uint64_t{kCount} + warm_ups);
  if (tc.reliable) {
    // No loss on the reliable path: every command the writer accepted came back, and no LowState is missing
    // after the first one received (the ticks count every command the echo accepted, warm-ups included).
    EXPECT_EQ(s.writes_ok, kCount) << "a reliable write waited 2 s for room: the echo hung";
    EXPECT_EQ(echoed_seq.size(), s.writes_ok);
    EXPECT_EQ(e["write_errors"], 0u) << echo.output();
    EXPECT_EQ(c.tick_gaps, 0u);
    EXPECT_EQ(c.ticks_missing, 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(Qos, Go2TwoProcess,
                         ::testing::Values(RoundTripCase{"best_effort", 61, false},
                                           RoundTripCase{"reliable", 62, true}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(Go2TwoProcessFaults, MalformedFramesFromAnotherProcessAreCountedPerKindAndDropped) {
  Go2DdsParticipant pp(Loopback(63));
  ReaderOptions ropt;
  ropt.reliability = Reliability::kReliable;  // so that the counts can be exact
  ropt.history_depth = 256;
  LowCmdReader reader(pp, ropt);
  Helper inj({"--domain", "63", "--mode", "inject-frames", "--count", "100"});
  ASSERT_TRUE(inj.started());
  std::vector<uint32_t> delivered;
  auto drain = [&] { reader.TakeEach([&](const LowCmdImage& c) { delivered.push_back(c.reserve); }); };
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (reader.counters().taken < 100 && std::chrono::steady_clock::now() < deadline) {
    if (reader.WaitForData(100ms)) drain();
  }
  ASSERT_EQ(inj.Wait(20s), 0) << inj.output();
  drain();
  const WireCounters& c = reader.counters();
  EXPECT_EQ(c.taken, 100u) << inj.output();
  EXPECT_EQ(c.accepted, 20u);
  EXPECT_EQ(c.bad_crc, 20u);
  EXPECT_EQ(c.bad_head, 20u);
  EXPECT_EQ(c.bad_level_flag, 20u);
  EXPECT_EQ(c.non_finite, 20u);
  ASSERT_EQ(delivered.size(), c.accepted);
  for (size_t i = 0; i < delivered.size(); ++i) EXPECT_EQ(delivered[i], 5 * i) << "only the good frames";
}

struct ImpostorResult {
  std::map<std::string, uint64_t> injector;
  WireCounters reader;
  uint32_t max_matched = 0;
};

ImpostorResult RunImpostor(uint32_t domain, const char* mode) {
  Go2DdsParticipant pp(Loopback(domain));
  ReaderOptions ropt;
  ropt.history_depth = 256;
  LowCmdReader reader(pp, ropt);
  Helper inj({"--domain", std::to_string(domain), "--mode", mode, "--count", "50"});
  ImpostorResult r;
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (!inj.Exited() && std::chrono::steady_clock::now() < deadline) {
    r.max_matched = std::max(r.max_matched, reader.matched_writers());
    if (reader.WaitForData(50ms)) reader.TakeEach([](const LowCmdImage&) {});
  }
  const int rc = inj.Wait(20s);
  EXPECT_EQ(rc, 0) << inj.output();
  reader.TakeEach([](const LowCmdImage&) {});
  r.injector = inj.Values();
  r.reader = reader.counters();
  return r;
}

TEST(Go2TwoProcessFaults, ShorterLayoutWithTypeInformationIsNeverMatched) {
  const ImpostorResult r = RunImpostor(64, "inject-short-typed");
  EXPECT_EQ(r.injector.at("matched"), 0u);
  EXPECT_EQ(r.max_matched, 0u);
  EXPECT_EQ(r.reader.taken, 0u);
}

TEST(Go2TwoProcessFaults, ShorterLayoutWithoutTypeInformationMatchesButCycloneDropsEverySample) {
  const ImpostorResult r = RunImpostor(65, "inject-short-untyped");
  EXPECT_EQ(r.injector.at("matched"), 1u);
  EXPECT_EQ(r.injector.at("written"), 50u);
  EXPECT_EQ(r.reader.taken, 0u);
}

TEST(Go2TwoProcessFaults, RightSizedGarbageArrivesAndIsRejectedByOurChecks) {
  const ImpostorResult r = RunImpostor(66, "inject-raw");
  EXPECT_EQ(r.injector.at("matched"), 1u);
  // Best effort: how many of the 50 arrive depends on when the reader's side of the match completes and on
  // the scheduler (on an idle loopback, all); that they arrive at all, and that every one is rejected, does
  // not.
  EXPECT_GE(r.reader.taken, 1u) << "right-sized garbage passes Cyclone's own checks";
  EXPECT_LE(r.reader.taken, 50u);
  EXPECT_EQ(r.reader.accepted, 0u);
  EXPECT_EQ(r.reader.bad_crc + r.reader.bad_head + r.reader.bad_level_flag + r.reader.non_finite,
            r.reader.taken);
}

}  // namespace
}  // namespace locomanip::go2
