#include "tools/common/scheduled_kill.hpp"

#include <signal.h>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace locomanip::tools {

KillSpec ParseKillSpec(const std::string& text) {
  const std::string expected =
      "--kill " + text + ": expected PROCESS@SECONDS or PROCESS@T0:T1 (0 <= T0 < T1)";
  const auto at = text.rfind('@');
  if (at == std::string::npos || at == 0 || at + 1 == text.size()) throw std::invalid_argument(expected);
  KillSpec k;
  k.process = text.substr(0, at);
  const std::string times = text.substr(at + 1);
  const auto colon = times.find(':');
  const auto number = [&](const std::string& t, double* v) {
    char* end = nullptr;
    *v = std::strtod(t.c_str(), &end);
    return !t.empty() && end == t.c_str() + t.size() && std::isfinite(*v) && *v >= 0;
  };
  if (colon == std::string::npos) {
    if (!number(times, &k.t0)) throw std::invalid_argument(expected);
    k.t1 = k.t0;
  } else if (!number(times.substr(0, colon), &k.t0) || !number(times.substr(colon + 1), &k.t1) ||
             !(k.t1 > k.t0)) {
    throw std::invalid_argument(expected);
  }
  return k;
}

double KillTime(const KillSpec& kill, int64_t seed) noexcept {
  const double x = static_cast<double>(seed) * 0.6180339887498949;
  return kill.t0 + (kill.t1 - kill.t0) * (x - std::floor(x));
}

ScheduledKill ParseScheduledKill(const std::string& text) {
  const std::string expected =
      "--kill " + text + ": expected PROCESS@SECONDS, e.g. nmpc@9.5 (SECONDS a number >= 0)";
  KillSpec spec;
  try {
    spec = ParseKillSpec(text);
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument(expected);
  }
  if (spec.t1 != spec.t0) throw std::invalid_argument(expected);  // one run, one time: no range
  ScheduledKill k;
  k.process = spec.process;
  k.at_s = spec.t0;
  return k;
}

int RunningPid(const StackSnapshot& snapshot, const std::string& name) noexcept {
  for (const auto& p : snapshot.processes) {
    if (name != p.supervised.name) continue;
    return p.supervised.state == ipc::SupervisedState::kRunning && p.supervised.pid > 0 ? p.supervised.pid
                                                                                        : -1;
  }
  return -1;
}

bool KillIfDue(ScheduledKill& kill, double elapsed_s, const StackSnapshot& snapshot) noexcept {
  if (kill.done || elapsed_s < kill.at_s) return false;
  const int pid = RunningPid(snapshot, kill.process);
  if (pid <= 0 || ::kill(pid, SIGKILL) != 0) return false;
  kill.done = true;
  kill.done_at_s = elapsed_s;
  kill.pid = pid;
  return true;
}

}  // namespace locomanip::tools
