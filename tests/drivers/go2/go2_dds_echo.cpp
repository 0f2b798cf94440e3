// go2_dds_echo: the far end of the Go2 link for multi-process tests, in a process of its own.
//
//   go2_dds_echo --domain N [--iface lo] [--seconds S] [--reliable] [--history N] [--mode MODE] [--count N]
//
// MODE echo (default): plays the simulator. Takes every LowCmd on rt/lowcmd and answers each accepted one
// with a
//   LowState on rt/lowstate: tick = 1, 2, 3, ...; sn and reserve copied from the command (the caller's send
//   timestamp and sequence number); motor_state[i].q = motor_cmd[i].q. Runs until SIGTERM/SIGINT or S
//   seconds.
// MODE inject-frames: sends N LowCmd frames cycling through good, bad CRC, bad head, bad level_flag, NaN,
// each
//   carrying its index in `reserve`.
// MODE inject-short-typed | inject-short-untyped | inject-raw: sends N impostor samples (impostor.hpp).
// MODE commander: a second commander on rt/lowcmd, as the Go2's sport-mode service is: publishes sealed
//   LowCmds at 500 Hz, limp (kp = kd = tau = 0, q = 9), until SIGTERM/SIGINT or S seconds.
//
// --history N (echo): KEEP_LAST depth of the LowCmd reader and of the LowState writer (default: those of
// ReaderOptions and WriterOptions); with --reliable and a depth above the samples ever in flight, nothing is
// lost.
//
// On exit it prints one line of counters to stdout, e.g.
//   echo taken=1250 accepted=1250 bad_crc=0 bad_head=0 bad_level_flag=0 non_finite=0 written=1250 ...
// and exits 0 (2 on bad arguments, 3 on a setup error).
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>

#include "drivers/go2/dds_link.hpp"
#include "impostor.hpp"

namespace {

using namespace std::chrono_literals;
using namespace locomanip::go2;

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) {
  g_stop = 1;
}

struct Args {
  uint32_t domain = kSimulatorDomainId;
  std::string iface = "lo";
  double seconds = 60.0;
  bool reliable = false;
  std::string mode = "echo";
  uint32_t count = 50;
  uint32_t history = 0;  // 0: the library defaults
};

int Echo(Go2DdsParticipant& pp, const Args& a) {
  ReaderOptions ropt;
  if (a.reliable) ropt.reliability = Reliability::kReliable;
  WriterOptions wopt;
  if (a.history > 0) ropt.history_depth = wopt.history_depth = a.history;
  LowCmdReader reader(pp, ropt);
  LowStateWriter writer(pp, wopt);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(a.seconds);
  uint32_t tick = 0;
  LowStateImage state{};
  while (!g_stop && std::chrono::steady_clock::now() < deadline) {
    if (!reader.WaitForData(50ms)) continue;
    reader.TakeEach([&](const LowCmdImage& cmd) {
      state.tick = ++tick;
      state.sn[0] = cmd.sn[0];
      state.sn[1] = cmd.sn[1];
      state.reserve = cmd.reserve;
      for (std::size_t i = 0; i < kMotorSlots; ++i) state.motor_state[i].q = cmd.motor_cmd[i].q;
      writer.Write(state);
    });
  }
  const WireCounters& c = reader.counters();
  std::printf(
      "echo taken=%llu accepted=%llu bad_crc=%llu bad_head=%llu bad_level_flag=%llu non_finite=%llu "
      "dds_sample_lost=%llu written=%llu write_errors=%llu\n",
      static_cast<unsigned long long>(c.taken), static_cast<unsigned long long>(c.accepted),
      static_cast<unsigned long long>(c.bad_crc), static_cast<unsigned long long>(c.bad_head),
      static_cast<unsigned long long>(c.bad_level_flag), static_cast<unsigned long long>(c.non_finite),
      static_cast<unsigned long long>(c.dds_sample_lost), static_cast<unsigned long long>(writer.written()),
      static_cast<unsigned long long>(writer.write_errors()));
  return 0;
}

int InjectFrames(Go2DdsParticipant& pp, const Args& a) {
  WriterOptions wopt;
  wopt.history_depth = 64;  // room for retransmissions to a reliable reader
  LowCmdWriter writer(pp, wopt);
  writer.WaitForReaders(1, 5s);
  std::this_thread::sleep_for(200ms);  // let the far side finish matching too
  for (uint32_t i = 0; i < a.count && !g_stop; ++i) {
    LowCmdImage cmd = CanonicalLowCmd();
    cmd.reserve = i;
    switch (i % 5) {
      case 0:
        StampCrc(&cmd);
        break;
      case 1:
        StampCrc(&cmd);
        cmd.crc ^= 0x80000000u;
        break;
      case 2:
        cmd.head[1] = 0x00;
        StampCrc(&cmd);
        break;
      case 3:
        cmd.level_flag = kLevelTrigger;
        StampCrc(&cmd);
        break;
      case 4:
        cmd.motor_cmd[FL_2].q = std::numeric_limits<float>::quiet_NaN();
        StampCrc(&cmd);
        break;
    }
    writer.WriteUnchecked(cmd);
    std::this_thread::sleep_for(5ms);
  }
  std::this_thread::sleep_for(300ms);  // leave time for acknowledgements before the writer goes away
  std::printf("inject matched=%u written=%llu write_errors=%llu\n", writer.matched_readers(),
              static_cast<unsigned long long>(writer.written()),
              static_cast<unsigned long long>(writer.write_errors()));
  return 0;
}

int Commander(Go2DdsParticipant& pp, const Args& a) {
  LowCmdWriter writer(pp);
  LowCmdImage cmd = CanonicalLowCmd();
  for (auto& m : cmd.motor_cmd) m.q = 9.f;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(a.seconds);
  while (!g_stop && std::chrono::steady_clock::now() < deadline) {
    writer.Write(cmd);
    std::this_thread::sleep_for(2ms);
  }
  std::printf("commander written=%llu write_errors=%llu\n", static_cast<unsigned long long>(writer.written()),
              static_cast<unsigned long long>(writer.write_errors()));
  return 0;
}

int InjectImpostor(Go2DdsParticipant& pp, const Args& a, test::Impostor kind) {
  const dds_entity_t topic =
      dds_create_topic(pp.handle(), test::ImpostorDescriptor(kind), kTopicLowCmd, nullptr, nullptr);
  if (topic < 0) throw std::runtime_error(std::string("impostor topic: ") + dds_strretcode(topic));
  const dds_entity_t writer = dds_create_writer(pp.handle(), topic, nullptr, nullptr);
  if (writer < 0) throw std::runtime_error(std::string("impostor writer: ") + dds_strretcode(writer));
  dds_publication_matched_status_t st{};
  const auto deadline = std::chrono::steady_clock::now() + 2s;
  while (std::chrono::steady_clock::now() < deadline) {
    dds_get_publication_matched_status(writer, &st);
    if (st.current_count > 0) break;
    std::this_thread::sleep_for(10ms);
  }
  std::this_thread::sleep_for(200ms);
  uint32_t written = 0;
  for (uint32_t i = 0; i < a.count && !g_stop; ++i) {
    test::ImpostorSample s = test::MakeImpostorSample(kind, i);
    if (dds_write(writer, &s) == DDS_RETCODE_OK) ++written;
    std::this_thread::sleep_for(5ms);
  }
  std::this_thread::sleep_for(300ms);
  dds_get_publication_matched_status(writer, &st);
  std::printf("inject matched=%u written=%u\n", st.current_count, written);
  dds_delete(writer);
  dds_delete(topic);
  return 0;
}

bool Parse(int argc, char** argv, Args* a) {
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    const char* v = nullptr;
    if (k == "--reliable") {
      a->reliable = true;
    } else if ((k == "--domain" || k == "--iface" || k == "--seconds" || k == "--mode" || k == "--count" ||
                k == "--history") &&
               (v = value()) != nullptr) {
      if (k == "--domain") a->domain = static_cast<uint32_t>(std::strtoul(v, nullptr, 10));
      if (k == "--iface") a->iface = v;
      if (k == "--seconds") a->seconds = std::strtod(v, nullptr);
      if (k == "--mode") a->mode = v;
      if (k == "--count") a->count = static_cast<uint32_t>(std::strtoul(v, nullptr, 10));
      if (k == "--history") a->history = static_cast<uint32_t>(std::strtoul(v, nullptr, 10));
    } else {
      std::fprintf(stderr, "go2_dds_echo: bad argument '%s'\n", k.c_str());
      return false;
    }
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (!Parse(argc, argv, &a)) return 2;
  std::signal(SIGTERM, OnSignal);
  std::signal(SIGINT, OnSignal);
  try {
    Go2DdsConfig cfg = Go2DdsConfig::Simulator();
    cfg.domain_id = a.domain;
    cfg.network_interface = a.iface;
    Go2DdsParticipant pp(cfg);
    int rc = 2;
    if (a.mode == "echo")
      rc = Echo(pp, a);
    else if (a.mode == "commander")
      rc = Commander(pp, a);
    else if (a.mode == "inject-frames")
      rc = InjectFrames(pp, a);
    else if (a.mode == "inject-short-typed")
      rc = InjectImpostor(pp, a, test::Impostor::kShortTyped);
    else if (a.mode == "inject-short-untyped")
      rc = InjectImpostor(pp, a, test::Impostor::kShortUntyped);
    else if (a.mode == "inject-raw")
      rc = InjectImpostor(pp, a, test::Impostor::kRawUntyped);
    else
      std::fprintf(stderr, "go2_dds_echo: unknown mode '%s'\n", a.mode.c_str());
    std::fflush(stdout);
    return rc;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "go2_dds_echo: %s\n", e.what());
    return 3;
  }
}
