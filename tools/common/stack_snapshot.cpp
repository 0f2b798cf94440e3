#include "tools/common/stack_snapshot.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "daemon/runtime/clock.hpp"
#include "daemon/runtime/lockstep_clock.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/segment.hpp"
#include "tools/common/json_writer.hpp"

namespace locomanip::tools {
namespace {

bool ChannelExists(const std::string& stack, const std::string& channel) {
  for (const auto& c : ipc::ListChannels(stack))
    if (c == channel) return true;
  return false;
}

template <class T>
bool ReadLatest(const std::string& stack, const std::string& channel, T* out, bool* writer_alive) {
  if (!ChannelExists(stack, channel)) return false;
  try {
    ipc::LatestReader<T> r(stack, channel);
    if (writer_alive) *writer_alive = r.WriterAlive();
    return r.Read(out);
  } catch (const ipc::Error&) {
    return false;
  }
}

}  // namespace

StackSnapshot TakeSnapshot(const std::string& stack, double tol) {
  StackSnapshot s;
  s.stack = stack;
  bool alive = false;
  if (!ReadLatest(stack, "supervisor.status", &s.status, &alive)) {
    s.problem = "no locomanip stack '" + stack + "' is running (no supervisor status in shared memory)";
    return s;
  }
  if (!alive) {
    s.problem = "the supervisor of stack '" + stack + "' is not running (last mode " +
                ipc::ToString(s.status.mode) + ": " + s.status.reason + ")";
    return s;
  }
  s.running = true;
  ipc::SupervisedProcesses table{};
  ReadLatest(stack, "supervisor.processes", &table, nullptr);
  s.lockstep = table.clock_lockstep != 0;
  const int64_t wall_now = runtime::MonotonicNowNs();
  s.clock_now_ns = wall_now;
  if (s.lockstep) runtime::InspectLockstepClock(stack, &s.clock_now_ns, nullptr, nullptr);
  s.mode_age_s = static_cast<double>(wall_now - s.status.mode_since_ns) / 1e9;

  auto fill = [&](ProcessSnapshot& p, const std::string& name, bool own_clock_wall) {
    if (ReadLatest(stack, "health." + name, &p.health, nullptr)) {
      p.has_health = true;
      const int64_t now = own_clock_wall ? wall_now : s.clock_now_ns;
      p.health_age_s = static_cast<double>(now - p.health.header.stamp_ns) / 1e9;
    }
  };
  for (uint32_t i = 0; i < table.count && i < ipc::kMaxSupervised; ++i) {
    ProcessSnapshot p;
    p.supervised = table.processes[i];
    fill(p, p.supervised.name, !s.lockstep);
    const float nominal = p.supervised.nominal_rate_hz;
    if (p.has_health && nominal > 0 && p.health.achieved_rate_hz > 0)
      p.rate_ok = std::fabs(p.health.achieved_rate_hz - nominal) <= tol * nominal;
    s.processes.push_back(p);
  }
  ProcessSnapshot sup;
  ipc::CopyText(sup.supervised.name, "supervisor");
  sup.supervised.pid = s.status.header.writer_id;
  sup.supervised.state = ipc::SupervisedState::kRunning;
  sup.supervised.critical = 1;
  sup.supervised.nominal_rate_hz = 0;
  fill(sup, "supervisor", true);
  if (sup.has_health) sup.supervised.nominal_rate_hz = static_cast<float>(1e9 / sup.health.period_ns);
  s.supervisor = sup;

  const auto mode = s.status.mode;
  if (mode != ipc::SafetyMode::kStandby && mode != ipc::SafetyMode::kArmed && mode != ipc::SafetyMode::kRunning)
    s.unhealthy_reasons.push_back(std::string("mode ") + ipc::ToString(mode) + ": " + s.status.reason);
  for (const auto& p : s.processes) {
    if (p.supervised.state != ipc::SupervisedState::kRunning)
      s.unhealthy_reasons.push_back(std::string(p.supervised.name) + " is " + ipc::ToString(p.supervised.state) +
                                    ": " + p.supervised.reason);
    else if (!p.rate_ok)
      s.unhealthy_reasons.push_back(std::string(p.supervised.name) + " rate out of band");
    // A fault the process reports itself (e.g. the Go2 driver's second LowCmd publisher) is named even while
    // the supervisor's mode does not show it, as in STANDBY, where it only refuses to arm.
    if (p.has_health && p.health.state == ipc::ProcessState::kFaulted)
      s.unhealthy_reasons.push_back(std::string(p.supervised.name) +
                                    " reports a fault: " + p.health.status_text);
  }
  s.healthy = s.unhealthy_reasons.empty();
  return s;
}

namespace {
void ProcessJson(JsonWriter& j, const ProcessSnapshot& p) {
  const auto& h = p.health;
  j.BeginObject();
  j.Field("name", p.supervised.name);
  j.Field("pid", static_cast<int64_t>(p.supervised.pid));
  j.Field("state", ipc::ToString(p.supervised.state));
  j.Field("critical", p.supervised.critical != 0);
  j.Field("restarts", p.supervised.restarts);
  j.Field("reason", p.supervised.reason);
  j.Field("nominal_rate_hz", static_cast<double>(p.supervised.nominal_rate_hz));
  if (p.has_health) {
    j.Field("process_state", ipc::ToString(h.state));
    j.Field("achieved_rate_hz", static_cast<double>(h.achieved_rate_hz));
    j.Field("rate_ok", p.rate_ok);
    j.Key("cycle_us").BeginObject();
    j.Field("last", static_cast<double>(h.cycle_last_us));
    j.Field("p50", static_cast<double>(h.cycle_p50_us));
    j.Field("p99", static_cast<double>(h.cycle_p99_us));
    j.Field("max", static_cast<double>(h.cycle_max_us));
    j.EndObject();
    j.Field("wake_late_p99_us", static_cast<double>(h.wake_late_p99_us));
    j.Field("cycles", h.cycles);
    j.Field("deadline_misses", h.overruns);
    j.Field("skipped_cycles", h.skipped_cycles);
    j.Field("heartbeat", h.heartbeat);
    j.Field("health_age_s", p.health_age_s);
    j.Field("status", h.status_text);
    j.Field("fault_code", h.fault_code);
    j.Key("inputs").BeginArray();
    for (uint32_t k = 0; k < h.num_inputs && k < static_cast<uint32_t>(ipc::kMaxHealthInputs); ++k) {
      j.BeginObject();
      j.Field("channel", h.inputs[k].name);
      if (h.inputs[k].age_ns >= 0) {
        j.Field("age_ms", static_cast<double>(h.inputs[k].age_ns) / 1e6);
      } else {
        j.Key("age_ms").Null();
      }
      j.Field("freshness", ipc::ToString(static_cast<ipc::Freshness>(h.inputs[k].freshness)));
      j.EndObject();
    }
    j.EndArray();
    j.Key("counters").BeginObject();
    for (uint32_t k = 0; k < h.num_counters && k < static_cast<uint32_t>(ipc::kMaxHealthCounters); ++k)
      j.Field(h.counters[k].name, h.counters[k].value);
    j.EndObject();
  } else {
    j.Key("achieved_rate_hz").Null();
  }
  j.EndObject();
}
}  // namespace

std::string SnapshotToJson(const StackSnapshot& s) {
  JsonWriter j;
  j.BeginObject();
  j.Field("stack", s.stack);
  j.Field("running", s.running);
  j.Field("healthy", s.healthy);
  if (!s.running) {
    j.Field("error", s.problem);
    j.Key("mode").Null();
    j.Key("processes").BeginArray().EndArray();
    j.EndObject();
    return j.str();
  }
  j.Key("mode").BeginObject();
  j.Field("name", ipc::ToString(s.status.mode));
  j.Field("reason", s.status.reason);
  j.Field("since_s", s.mode_age_s);
  j.Field("changes", s.status.mode_changes);
  j.EndObject();
  j.Field("clock", s.lockstep ? "lockstep" : "wall");
  j.Field("clock_now_s", static_cast<double>(s.clock_now_ns) / 1e9);
  j.Field("config", s.status.config_path);
  j.Key("unhealthy_reasons").BeginArray();
  for (const auto& r : s.unhealthy_reasons) j.Value(r);
  j.EndArray();
  j.Key("supervisor");
  if (s.supervisor) {
    ProcessJson(j, *s.supervisor);
  } else {
    j.Null();
  }
  j.Key("processes").BeginArray();
  for (const auto& p : s.processes) ProcessJson(j, p);
  j.EndArray();
  j.EndObject();
  return j.str();
}

std::string SnapshotToTable(const StackSnapshot& s) {
  std::ostringstream os;
  if (!s.running) {
    os << s.problem << "\n";
    return os.str();
  }
  char line[512];
  std::snprintf(line, sizeof(line), "stack %s  mode %s (%.1f s): %s\nclock %s%s  config %s\n", s.stack.c_str(),
                ipc::ToString(s.status.mode), s.mode_age_s, s.status.reason, s.lockstep ? "lockstep t=" : "wall",
                s.lockstep ? (std::to_string(static_cast<double>(s.clock_now_ns) / 1e9) + " s").c_str() : "",
                s.status.config_path);
  os << line << "\n";
  std::snprintf(line, sizeof(line), "%-16s %7s %-9s %8s %8s %8s %8s %8s %8s %7s %5s  %s\n", "process", "pid",
                "state", "rate", "achieved", "last_us", "p50_us", "p99_us", "max_us", "misses", "rst", "inputs (age ms)");
  os << line;
  auto row = [&](const ProcessSnapshot& p) {
    const auto& h = p.health;
    std::string inputs;
    if (p.has_health) {
      for (uint32_t k = 0; k < h.num_inputs && k < static_cast<uint32_t>(ipc::kMaxHealthInputs); ++k) {
        char b[80];
        if (h.inputs[k].age_ns >= 0)
          std::snprintf(b, sizeof(b), "%s%s %.1f", inputs.empty() ? "" : ", ", h.inputs[k].name,
                        static_cast<double>(h.inputs[k].age_ns) / 1e6);
        else
          std::snprintf(b, sizeof(b), "%s%s -", inputs.empty() ? "" : ", ", h.inputs[k].name);
        inputs += b;
      }
    }
    if (p.has_health) {
      std::snprintf(line, sizeof(line), "%-16s %7d %-9s %8.1f %8.1f%s %8.1f %8.1f %8.1f %8.1f %7llu %5u  %s\n",
                    p.supervised.name, p.supervised.pid, ipc::ToString(p.supervised.state),
                    static_cast<double>(p.supervised.nominal_rate_hz), static_cast<double>(h.achieved_rate_hz),
                    p.rate_ok ? " " : "!", static_cast<double>(h.cycle_last_us), static_cast<double>(h.cycle_p50_us),
                    static_cast<double>(h.cycle_p99_us), static_cast<double>(h.cycle_max_us),
                    static_cast<unsigned long long>(h.overruns), p.supervised.restarts, inputs.c_str());
    } else {
      std::snprintf(line, sizeof(line), "%-16s %7d %-9s %8.1f %8s  %s\n", p.supervised.name, p.supervised.pid,
                    ipc::ToString(p.supervised.state), static_cast<double>(p.supervised.nominal_rate_hz), "-",
                    p.supervised.reason);
    }
    os << line;
  };
  if (s.supervisor) row(*s.supervisor);
  for (const auto& p : s.processes) row(p);
  if (!s.healthy) {
    os << "\nUNHEALTHY:\n";
    for (const auto& r : s.unhealthy_reasons) os << "  - " << r << "\n";
  } else {
    os << "\nhealthy\n";
  }
  return os.str();
}

}  // namespace locomanip::tools
