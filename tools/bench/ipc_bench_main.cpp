// locomanip-bench-ipc (`locomanip bench ipc`): what our shared-memory channels cost, against iceoryx 2.0.3
// measured the same way in the same run. Prints a table (or --json). What every number includes: README.md
// next to this file.
#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/utsname.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "ipc/segment.hpp"
#include "tools/bench/ipc_bench.hpp"
#include "tools/common/json_writer.hpp"

namespace locomanip::bench {
namespace {

// ---- RouDi (iceoryx's broker)
// ---------------------------------------------------------------------------------
volatile sig_atomic_t g_roudi_pid = 0;  // started by us; killed on exit and on SIGINT/SIGTERM
char g_unlink_paths[12][96];  // our segments, removed by the signal handler (shm_unlink is async-safe)
int g_unlink_count = 0;

void OnSignal(int sig) {
  if (g_roudi_pid > 0) kill(g_roudi_pid, SIGTERM);
  for (int i = 0; i < g_unlink_count; ++i) shm_unlink(g_unlink_paths[i]);
  _exit(128 + sig);
}

// A live (not zombie) process whose command is iox-roudi, or 0.
pid_t FindRunningRouDi() {
  DIR* d = opendir("/proc");
  if (d == nullptr) return 0;
  pid_t found = 0;
  while (dirent* e = readdir(d)) {
    char* end = nullptr;
    const long pid = std::strtol(e->d_name, &end, 10);
    if (*end != '\0' || pid <= 0) continue;
    std::ifstream stat(std::string("/proc/") + e->d_name + "/stat");
    std::string line;
    if (!std::getline(stat, line)) continue;
    const auto open = line.find('(');
    const auto close = line.rfind(')');
    if (open == std::string::npos || close == std::string::npos || close + 2 >= line.size()) continue;
    const std::string comm = line.substr(open + 1, close - open - 1);
    const char state = line[close + 2];
    if (comm == "iox-roudi" && state != 'Z' && state != 'X') {
      found = static_cast<pid_t>(pid);
      break;
    }
  }
  closedir(d);
  return found;
}

std::string ReadFile(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

struct RouDi {
  std::string status;  // "started (pid N)", "reused (pid N)"
  std::string dir;
  pid_t pid = 0;  // ours to stop
};

// Starts iox-roudi as our child with a small config of its own (mempools for 64 B .. 1 KiB messages) and
// waits for "RouDi is ready for clients" in its log. Reuses a RouDi that is already running (there is one per
// machine in iceoryx 2.0: fixed socket /tmp/roudi). Returns an error message, or "" on success.
std::string StartRouDi(const std::string& exe, RouDi* r) {
  if (const pid_t running = FindRunningRouDi(); running != 0) {
    r->status = "reused the running RouDi (pid " + std::to_string(running) + "; its mempool config applies)";
    return "";
  }
  if (::access(exe.c_str(), X_OK) != 0) return "iox-roudi not found at " + exe + " (install package iceoryx)";
  char tmpl[] = "/tmp/locomanip-bench-ipc.XXXXXX";
  if (mkdtemp(tmpl) == nullptr) return std::string("mkdtemp failed: ") + std::strerror(errno);
  r->dir = tmpl;
  const std::string cfg = r->dir + "/roudi.toml";
  const std::string log = r->dir + "/roudi.log";
  {
    std::ofstream f(cfg);
    f << "# written by locomanip-bench-ipc\n[general]\nversion = 1\n\n[[segment]]\n\n"
         "[[segment.mempool]]\nsize = 128\ncount = 2000\n\n"
         "[[segment.mempool]]\nsize = 512\ncount = 2000\n\n"
         "[[segment.mempool]]\nsize = 2048\ncount = 2000\n";
  }
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) return "fork failed";
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      close(fd);
    }
    const int devnull = open("/dev/null", O_RDONLY);
    if (devnull >= 0) dup2(devnull, STDIN_FILENO);
    execl(exe.c_str(), exe.c_str(), "-c", cfg.c_str(), "-l", "info", static_cast<char*>(nullptr));
    std::perror("exec iox-roudi");
    _exit(127);
  }
  r->pid = pid;
  g_roudi_pid = pid;
  const int64_t deadline = MonoNs() + 15000000000LL;
  for (;;) {
    if (ReadFile(log).find("RouDi is ready for clients") != std::string::npos) break;
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      r->pid = 0;
      g_roudi_pid = 0;
      return "iox-roudi exited during start-up; its log (" + log + "):\n" + ReadFile(log);
    }
    if (MonoNs() > deadline) {
      return "iox-roudi did not report ready within 15 s; its log (" + log + "):\n" + ReadFile(log);
    }
    usleep(10000);
  }
  r->status = "started by this run (pid " + std::to_string(pid) + ", config " + cfg + ")";
  return "";
}

void StopRouDi(RouDi* r, bool keep_dir) {
  if (r->pid > 0) {
    kill(r->pid, SIGTERM);
    const int64_t deadline = MonoNs() + 10000000000LL;
    while (waitpid(r->pid, nullptr, WNOHANG) == 0) {
      if (MonoNs() > deadline) {
        kill(r->pid, SIGKILL);
        waitpid(r->pid, nullptr, 0);
        break;
      }
      usleep(10000);
    }
    r->pid = 0;
    g_roudi_pid = 0;
  }
  if (!r->dir.empty() && !keep_dir) {
    std::remove((r->dir + "/roudi.toml").c_str());
    std::remove((r->dir + "/roudi.log").c_str());
    rmdir(r->dir.c_str());
  }
}

// ---- machine
// ---------------------------------------------------------------------------------------------------
struct Machine {
  long nproc = 0;
  std::string model, kernel, clocksource;
  double clock_overhead_ns = 0;
};

std::string Trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\t')) s.pop_back();
  std::size_t i = 0;
  while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
  return s.substr(i);
}

Machine DescribeMachine() {
  Machine m;
  m.nproc = sysconf(_SC_NPROCESSORS_ONLN);
  std::ifstream cpu("/proc/cpuinfo");
  for (std::string line; std::getline(cpu, line);) {
    if (line.rfind("model name", 0) == 0) {
      m.model = Trim(line.substr(line.find(':') + 1));
      break;
    }
  }
  utsname u{};
  if (uname(&u) == 0) m.kernel = std::string(u.sysname) + " " + u.release;
  m.clocksource = Trim(ReadFile("/sys/devices/system/clocksource/clocksource0/current_clocksource"));
  // Cost of one clock read (what each batch adds once, i.e. overhead/batch per op).
  std::vector<double> v;
  for (int k = 0; k < 200; ++k) {
    const int64_t t0 = MonoNs();
    for (int i = 0; i < 100; ++i) {
      const int64_t t = MonoNs();
      Escape(&t);
    }
    v.push_back(static_cast<double>(MonoNs() - t0) / 101.0);
  }
  m.clock_overhead_ns = Summarise(v).p50;
  return m;
}

// ---- output
// ----------------------------------------------------------------------------------------------------
std::string Method(const Options& o) {
  char b[1600];
  std::snprintf(
      b, sizeof(b),
      "write/read cost: %zu timed batches of %zu back-to-back ops (after %zu warm-up batches), each batch "
      "timed with two CLOCK_MONOTONIC reads, per-op = batch time / %zu; p50/p99/max over the batch "
      "averages; one process pinned to CPU %d%s, warm caches, no sleeping reader. ring: 304 B messages, "
      "writer and reader processes on CPUs %d/%d (SCHED_OTHER), writer at most %zu messages ahead of the "
      "reader's acks "
      "(ack every %zu msgs and when empty), %zu repeats x %zu msgs, msgs/s per repeat; 'poll+sleep' = the "
      "idle side polls up to %lld us then sleeps, 'sleep' = it sleeps at once. wake-up: 304 B ping-pong "
      "between two processes on CPUs %d/%d%s, %lld us idle gap before each ping, one-way = responder "
      "wake stamp - sender publish stamp (CLOCK_MONOTONIC, shared), %zu samples",
      o.batches, o.batch, std::max<std::size_t>(o.batches / 10, 20), o.batch, o.cpu_a,
      o.rt ? " (SCHED_OTHER, nice -20)" : " (SCHED_OTHER)", o.cpu_a, o.cpu_b, o.ring_window,
      std::max<std::size_t>(o.ring_window / 4, 1), o.ring_repeats, o.ring_msgs,
      static_cast<long long>(o.ring_spin_us), o.cpu_a, o.cpu_b,
      o.rt ? " (SCHED_FIFO 80, mlockall)" : " (SCHED_OTHER)", static_cast<long long>(o.gap_us), o.samples);
  return b;
}

double Ratio(double iox, double ours) {
  return (ours > 0 && iox > 0) ? iox / ours : NAN;
}

void PrintRow(const char* name, const Stats& a, const Stats* b, double scale_fmt_digits,
              bool higher_is_better) {
  auto num = [&](double v) {
    char s[32];
    if (std::isnan(v)) return std::string("     n/a");
    if (v >= 1e6) {
      std::snprintf(s, sizeof(s), "%8.3gM", v / 1e6);
    } else {
      std::snprintf(s, sizeof(s), "%8.*f", static_cast<int>(scale_fmt_digits), v);
    }
    return std::string(s);
  };
  std::string line;
  char head[48];
  std::snprintf(head, sizeof(head), "%-30s", name);
  line += head;
  line += " " + num(a.valid() ? a.p50 : NAN) + " " +
          num(a.valid() ? (higher_is_better ? a.min : a.p99) : NAN) + " " +
          num(a.valid() ? (higher_is_better ? a.max : a.max) : NAN);
  line += "  |";
  const bool hb = b != nullptr && b->valid();
  line += " " + num(hb ? b->p50 : NAN) + " " + num(hb ? (higher_is_better ? b->min : b->p99) : NAN) + " " +
          num(hb ? b->max : NAN);
  line += "  |";
  char r[64];
  if (hb && a.valid()) {
    const double r50 = Ratio(b->p50, a.p50);
    const double r99 = higher_is_better ? Ratio(b->min, a.min) : Ratio(b->p99, a.p99);
    std::snprintf(r, sizeof(r), " %7.2f %7.2f", r50, r99);
  } else {
    std::snprintf(r, sizeof(r), " %7s %7s", "n/a", "n/a");
  }
  line += r;
  std::puts(line.c_str());
}

void PrintTable(const Options& o, const Machine& m, const ImplResult& ours, const ImplResult* iox,
                const std::string& iox_status) {
  std::printf(
      "locomanip-bench-ipc | machine: %ld CPUs, %s, %s, clocksource %s, clock read %.1f ns (adds %.2f ns/op "
      "to batch averages)\n",
      m.nproc, m.model.c_str(), m.kernel.c_str(), m.clocksource.c_str(), m.clock_overhead_ns,
      m.clock_overhead_ns / static_cast<double>(o.batch));
  std::printf("method: %s\n", Method(o).c_str());
  std::printf("iceoryx 2.0.3: %s\n", iox_status.c_str());
  std::printf(
      "ratio = iceoryx / ours (costs and latencies: > 1 means ours is faster; throughput: < 1 means ours is "
      "faster). Throughput rows show median, min, max over repeats.\n\n");
  std::printf("%-30s %8s %8s %8s  | %8s %8s %8s  | %7s %7s\n", "metric", "ours p50", "p99", "max", "iox p50",
              "p99", "max", "r p50", "r p99");
  std::printf("%s\n", std::string(30 + 3 * 9 + 3 + 3 * 9 + 3 + 16, '-').c_str());
  const Stats none;
  for (int s = 0; s < kNumSizes; ++s) {
    char name[64];
    std::snprintf(name, sizeof(name), "write %zu B (ns/op)", kSizes[s]);
    PrintRow(name, ours.write_ns[s], iox ? &iox->write_ns[s] : nullptr, 1, false);
  }
  for (int s = 0; s < kNumSizes; ++s) {
    char name[64];
    std::snprintf(name, sizeof(name), "read %zu B (ns/op)", kSizes[s]);
    PrintRow(name, ours.read_ns[s], iox ? &iox->read_ns[s] : nullptr, 1, false);
  }
  for (int s = 0; s < kNumSizes; ++s) {
    char name[64];
    std::snprintf(name, sizeof(name), "iox take only %zu B (ns/op)", kSizes[s]);
    // Compared against our Read: the closest thing we have (ours always copies).
    PrintRow(name, ours.read_ns[s], iox ? &iox->take_only_ns[s] : nullptr, 1, false);
  }
  PrintRow("ring 304 B poll+sleep (msgs/s)", ours.ring_msgs_per_s, iox ? &iox->ring_msgs_per_s : nullptr, 0,
           true);
  PrintRow("ring 304 B sleep (msgs/s)", ours.ring_sleep_msgs_per_s,
           iox ? &iox->ring_sleep_msgs_per_s : nullptr, 0, true);
  PrintRow("wake-up one-way 304 B (us)", ours.wake_us, iox ? &iox->wake_us : nullptr, 1, false);
  PrintRow("wake-up RTT/2 304 B (us)", ours.rtt_half_us, iox ? &iox->rtt_half_us : nullptr, 1, false);
  (void)none;
  std::printf(
      "\nring messages lost: ours %.0f, iceoryx %s; wake-up waits that timed out (1 s): ours %.0f, "
      "iceoryx %s\n",
      ours.ring_lost, iox ? std::to_string(static_cast<long long>(iox->ring_lost)).c_str() : "n/a",
      ours.wake_timeouts, iox ? std::to_string(static_cast<long long>(iox->wake_timeouts)).c_str() : "n/a");
  std::printf(
      "\"iox take only\" rows: ours = Read (always copies the message out), iceoryx = take + one field read "
      "in place + release (zero copy).\n");
  if (!ours.error.empty()) std::printf("ours FAILED: %s\n", ours.error.c_str());
  if (iox != nullptr && !iox->error.empty()) std::printf("iceoryx FAILED: %s\n", iox->error.c_str());
}

void StatsFields(tools::JsonWriter& j, const std::string& prefix, const Stats& s) {
  if (!s.valid()) {
    j.Key(prefix + "_p50").Null().Key(prefix + "_p99").Null().Key(prefix + "_max").Null();
    return;
  }
  j.Field(prefix + "_p50", s.p50).Field(prefix + "_p99", s.p99).Field(prefix + "_max", s.max);
}

void ImplFields(tools::JsonWriter& j, const ImplResult& r, bool with_take_only) {
  StatsFields(j, "write_ns", r.write_ns[kMainSizeIndex]);
  StatsFields(j, "read_ns", r.read_ns[kMainSizeIndex]);
  if (with_take_only) StatsFields(j, "take_only_ns", r.take_only_ns[kMainSizeIndex]);
  StatsFields(j, "wake_us", r.wake_us);
  StatsFields(j, "rtt_half_us", r.rtt_half_us);
  if (r.ring_msgs_per_s.valid()) {
    j.Field("ring_msgs_per_s", r.ring_msgs_per_s.p50)
        .Field("ring_msgs_per_s_min", r.ring_msgs_per_s.min)
        .Field("ring_msgs_per_s_max", r.ring_msgs_per_s.max);
  } else {
    j.Key("ring_msgs_per_s").Null();
  }
  if (r.ring_sleep_msgs_per_s.valid()) {
    j.Field("ring_sleep_msgs_per_s", r.ring_sleep_msgs_per_s.p50)
        .Field("ring_sleep_msgs_per_s_min", r.ring_sleep_msgs_per_s.min)
        .Field("ring_sleep_msgs_per_s_max", r.ring_sleep_msgs_per_s.max);
  } else {
    j.Key("ring_sleep_msgs_per_s").Null();
  }
  j.Field("ring_lost", r.ring_lost).Field("wake_timeouts", r.wake_timeouts);
  j.Key("sizes").BeginObject();
  for (int s = 0; s < kNumSizes; ++s) {
    j.Key(std::to_string(kSizes[s])).BeginObject();
    StatsFields(j, "write_ns", r.write_ns[s]);
    StatsFields(j, "read_ns", r.read_ns[s]);
    if (with_take_only) StatsFields(j, "take_only_ns", r.take_only_ns[s]);
    j.EndObject();
  }
  j.EndObject();
  if (!r.error.empty()) j.Field("error", r.error);
}

void RatioField(tools::JsonWriter& j, const std::string& key, const Stats& ours, const Stats& iox,
                bool use_p99) {
  if (!ours.valid() || !iox.valid()) {
    j.Key(key).Null();
    return;
  }
  j.Field(key, use_p99 ? Ratio(iox.p99, ours.p99) : Ratio(iox.p50, ours.p50));
}

std::string Json(const Options& o, const Machine& m, const ImplResult& ours, const ImplResult* iox,
                 const std::string& iox_status, const std::string& iox_error) {
  tools::JsonWriter j;
  j.BeginObject();
  j.Field("benchmark", "locomanip-bench-ipc").Field("message_bytes", 304).Field("method", Method(o));
  j.Key("machine").BeginObject();
  j.Field("nproc", static_cast<int64_t>(m.nproc)).Field("model_name", m.model).Field("kernel", m.kernel);
  j.Field("clocksource", m.clocksource).Field("clock_read_ns", m.clock_overhead_ns);
  j.EndObject();
  j.Key("config").BeginObject();
  j.Field("quick", o.quick).Field("samples", static_cast<uint64_t>(o.samples));
  j.Field("batches", static_cast<uint64_t>(o.batches)).Field("batch", static_cast<uint64_t>(o.batch));
  j.Field("ring_msgs", static_cast<uint64_t>(o.ring_msgs))
      .Field("ring_repeats", static_cast<uint64_t>(o.ring_repeats));
  j.Field("ring_window", static_cast<uint64_t>(o.ring_window)).Field("ring_capacity", o.ring_capacity);
  j.Field("ring_spin_us", static_cast<int64_t>(o.ring_spin_us))
      .Field("gap_us", static_cast<int64_t>(o.gap_us))
      .Field("pinned", o.pin)
      .Field("cpu_a", o.cpu_a);
  j.Field("cpu_b", o.cpu_b).Field("sched_fifo", o.rt);
  j.EndObject();
  ImplFields(j, ours, false);
  j.Key("iceoryx");
  if (iox != nullptr) {
    j.BeginObject();
    j.Field("version", "2.0.3").Field("roudi", iox_status);
    ImplFields(j, *iox, true);
    j.EndObject();
  } else {
    j.BeginObject().Field("version", "2.0.3").Field("error", iox_error).EndObject();
  }
  j.Key("ratio").BeginObject();
  j.Field("definition", "iceoryx / ours");
  if (iox != nullptr) {
    RatioField(j, "write_ns_p50", ours.write_ns[kMainSizeIndex], iox->write_ns[kMainSizeIndex], false);
    RatioField(j, "write_ns_p99", ours.write_ns[kMainSizeIndex], iox->write_ns[kMainSizeIndex], true);
    RatioField(j, "read_ns_p50", ours.read_ns[kMainSizeIndex], iox->read_ns[kMainSizeIndex], false);
    RatioField(j, "read_ns_p99", ours.read_ns[kMainSizeIndex], iox->read_ns[kMainSizeIndex], true);
    RatioField(j, "wake_us_p50", ours.wake_us, iox->wake_us, false);
    RatioField(j, "wake_us_p99", ours.wake_us, iox->wake_us, true);
    RatioField(j, "ring_msgs_per_s", ours.ring_msgs_per_s, iox->ring_msgs_per_s, false);
    RatioField(j, "ring_sleep_msgs_per_s", ours.ring_sleep_msgs_per_s, iox->ring_sleep_msgs_per_s, false);
  } else {
    for (const char* k : {"write_ns_p50", "write_ns_p99", "read_ns_p50", "read_ns_p99", "wake_us_p50",
                          "wake_us_p99", "ring_msgs_per_s", "ring_sleep_msgs_per_s"}) {
      j.Key(k).Null();
    }
  }
  j.EndObject();
  j.EndObject();
  return j.str();
}

void Usage(FILE* out) {
  std::fprintf(
      out,
      "usage: locomanip-bench-ipc [options]   (also: locomanip bench ipc ...)\n"
      "Measures our shared-memory channels against iceoryx 2.0.3 (starts iox-roudi itself).\n\n"
      "  --json            print one JSON object on stdout instead of the table\n"
      "  --quick           short run (smoke test): 500 wake-up samples, 200 batches, 2 x 100k ring msgs\n"
      "  --samples N       wake-up round trips per implementation (default 10000)\n"
      "  --batches N       timed batches per operation and size (default 2000)\n"
      "  --batch N         operations per batch, 1..256 (default 200)\n"
      "  --ring-msgs N     messages per ring repeat (default 500000)\n"
      "  --ring-repeats N  ring repeats (default 5)\n"
      "  --gap-us N        idle time before each ping (default 200)\n"
      "  --ring-spin-us N  ring, adaptive mode: the idle side polls this long before sleeping (default 20)\n"
      "  --only PARTS      comma list of cost, ring, wake (default all)\n"
      "  --cpus A,B        CPUs of the two sides (default 0,1)\n"
      "  --no-pin          do not pin processes to CPUs\n"
      "  --no-rt           plain SCHED_OTHER everywhere (default, when permitted: SCHED_FIFO 80 + mlockall "
      "for\n"
      "                    the wake-up processes, nice -20 for the cost process; ring stays SCHED_OTHER)\n"
      "  --no-iceoryx      measure ours only\n"
      "  --roudi PATH      iox-roudi executable (default /usr/bin/iox-roudi)\n"
      "Exit status: 0 all measured, 1 a measurement of ours failed, 2 usage, 3 iceoryx unavailable or "
      "failed (ours still reported).\n");
}

bool ParseSize(const char* s, std::size_t* out) {
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(s, &end, 10);
  if (errno != 0 || end == s || *end != '\0' || v == 0) return false;
  *out = static_cast<std::size_t>(v);
  return true;
}

// The command line into o (and roudi_exe). Returns an exit status to stop with (usage, --help), or -1 to go
// on.
int ParseArgs(int argc, char** argv, Options& o, std::string& roudi_exe) {
  // --quick first: it sets the defaults that the other options then override, wherever it appears.
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) {
      o.quick = true;
      o.samples = 500;
      o.batches = 200;
      o.ring_msgs = 100000;
      o.ring_repeats = 2;
    }
  }
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto need = [&](std::size_t* v) {
      if (i + 1 >= argc || !ParseSize(argv[i + 1], v)) {
        std::fprintf(stderr, "locomanip-bench-ipc: %s needs a positive integer\n", a.c_str());
        std::exit(2);
      }
      ++i;
    };
    std::size_t tmp = 0;
    if (a == "--json") {
      o.json = true;
    } else if (a == "--quick") {
    } else if (a == "--samples") {
      need(&o.samples);
    } else if (a == "--batches") {
      need(&o.batches);
    } else if (a == "--batch") {
      need(&o.batch);
    } else if (a == "--ring-msgs") {
      need(&o.ring_msgs);
    } else if (a == "--ring-repeats") {
      need(&o.ring_repeats);
    } else if (a == "--gap-us") {
      need(&tmp);
      o.gap_us = static_cast<int64_t>(tmp);
    } else if (a == "--cpus" && i + 1 < argc) {
      if (std::sscanf(argv[++i], "%d,%d", &o.cpu_a, &o.cpu_b) != 2) {
        std::fprintf(stderr, "locomanip-bench-ipc: --cpus wants A,B\n");
        return 2;
      }
    } else if (a == "--only" && i + 1 < argc) {
      const std::string parts = std::string(",") + argv[++i] + ",";
      o.run_cost = parts.find(",cost,") != std::string::npos;
      o.run_ring = parts.find(",ring,") != std::string::npos;
      o.run_wake = parts.find(",wake,") != std::string::npos;
      if (!o.run_cost && !o.run_ring && !o.run_wake) {
        std::fprintf(stderr, "locomanip-bench-ipc: --only wants a comma list of cost, ring, wake\n");
        return 2;
      }
    } else if (a == "--ring-spin-us") {
      need(&tmp);
      o.ring_spin_us = static_cast<int64_t>(tmp);
    } else if (a == "--no-pin") {
      o.pin = false;
    } else if (a == "--rt") {
      o.rt = true;
    } else if (a == "--no-rt") {
      o.rt = false;
    } else if (a == "--no-iceoryx") {
      o.iceoryx = false;
    } else if (a == "--roudi" && i + 1 < argc) {
      roudi_exe = argv[++i];
    } else if (a == "--help" || a == "-h") {
      Usage(stdout);
      return 0;
    } else {
      std::fprintf(stderr, "locomanip-bench-ipc: unknown argument '%s'\n\n", a.c_str());
      Usage(stderr);
      return 2;
    }
  }
  return -1;
}

// The options this machine allows: the batch size, the CPUs (false: refused, reported), and SCHED_FIFO (tried
// on ourselves, then given back; not permitted: measuring under SCHED_OTHER). Names the run's stack and
// instance.
bool SettleOptions(Options& o) {
  if (o.batch > 256) {
    std::fprintf(stderr,
                 "locomanip-bench-ipc: --batch must be <= 256 (iceoryx's subscriber queue capacity)\n");
    return false;
  }
  const long nproc = sysconf(_SC_NPROCESSORS_ONLN);
  if (!o.pin) {
    o.cpu_a = o.cpu_b = -1;
  } else if (o.cpu_a >= nproc || o.cpu_b >= nproc || o.cpu_a < 0 || o.cpu_b < 0) {
    std::fprintf(stderr, "locomanip-bench-ipc: --cpus %d,%d: this machine has %ld CPUs\n", o.cpu_a, o.cpu_b,
                 nproc);
    return false;
  }
  if (o.rt) {  // permitted? (try on ourselves, then go back)
    sched_param sp{};
    sp.sched_priority = 1;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0) {
      sp.sched_priority = 0;
      sched_setscheduler(0, SCHED_OTHER, &sp);
    } else {
      Progress("SCHED_FIFO not permitted (%s): measuring under SCHED_OTHER", std::strerror(errno));
      o.rt = false;
    }
  }
  o.stack = "bench" + std::to_string(getpid());
  o.instance = "run" + std::to_string(getpid());
  return true;
}

// Our segments, for the signal handler and the final clean-up; SIGINT/SIGTERM remove them (and stop RouDi).
void InstallCleanup(const std::string& stack) {
  for (const char* ch : {"bench.cost64", "bench.cost304", "bench.cost1024", "bench.ring", "bench.ring.ack",
                         "bench.ringsleep", "bench.ringsleep.ack", "bench.ping", "bench.pong"}) {
    std::snprintf(g_unlink_paths[g_unlink_count++], sizeof(g_unlink_paths[0]), "%s",
                  locomanip::ipc::SegmentPath(stack, ch).c_str());
  }
  signal(SIGINT, OnSignal);
  signal(SIGTERM, OnSignal);
  signal(SIGPIPE, SIG_IGN);
}

// iceoryx's measurement, or why there is none: the RouDi status line, and the error if it did not run.
struct IceoryxOutcome {
  ImplResult result;
  bool measured = false;
  std::string status, error;
};

IceoryxOutcome MeasureIceoryx(const Options& o, const std::string& roudi_exe) {
  IceoryxOutcome out;
#if LOCOMANIP_BENCH_HAVE_ICEORYX
  if (o.iceoryx) {
    RouDi roudi;
    out.error = StartRouDi(roudi_exe, &roudi);
    if (out.error.empty()) {
      out.status = roudi.status;
      Progress("iceoryx: RouDi %s", roudi.status.c_str());
      out.result = RunIceoryx(o);
      out.measured = true;
      if (!out.result.error.empty() && !roudi.dir.empty()) {
        out.result.error += " (RouDi log kept: " + roudi.dir + "/roudi.log)";
      }
      StopRouDi(&roudi, !out.result.error.empty());
    } else {
      out.error = "iox-roudi could not start: " + out.error;
      Progress("%s", out.error.c_str());
      StopRouDi(&roudi, true);
    }
  } else {
    out.error = "disabled (--no-iceoryx)";
  }
#else
  (void)o;
  (void)roudi_exe;
  out.error = "not built: iceoryx_posh was not found at configure time";
#endif
  if (!out.measured) out.status = out.error;
  return out;
}

}  // namespace
}  // namespace locomanip::bench

int main(int argc, char** argv) {
  using namespace locomanip::bench;
  Options o;
  std::string roudi_exe = "/usr/bin/iox-roudi";
  if (const int status = ParseArgs(argc, argv, o, roudi_exe); status >= 0) return status;
  if (!SettleOptions(o)) return 2;
  InstallCleanup(o.stack);

  const Machine m = DescribeMachine();
  Progress("machine: %ld CPUs, %s; %s", m.nproc, m.model.c_str(), o.quick ? "quick run" : "full run");
  const ImplResult ours = RunOurs(o);
  locomanip::ipc::UnlinkStack(o.stack);
  const IceoryxOutcome iceoryx = MeasureIceoryx(o, roudi_exe);
  const ImplResult* iox = iceoryx.measured ? &iceoryx.result : nullptr;

  if (o.json) {
    std::printf("%s\n", Json(o, m, ours, iox, iceoryx.status, iceoryx.error).c_str());
  } else {
    PrintTable(o, m, ours, iox, iceoryx.status);
  }
  if (!ours.error.empty()) return 1;
  if (iox == nullptr ? o.iceoryx : !iox->error.empty()) return 3;
  return 0;
}
