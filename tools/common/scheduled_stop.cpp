#include "tools/common/scheduled_stop.hpp"

#include <signal.h>

#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace locomanip::tools {

namespace {

bool ParseSeconds(const std::string& t, double* v) {
  char* end = nullptr;
  *v = std::strtod(t.c_str(), &end);
  return !t.empty() && end == t.c_str() + t.size() && std::isfinite(*v);
}

}  // namespace

StopSpec ParseStopSpec(const std::string& text) {
  const std::string expected =
      "--stop " + text +
      ": expected PROCESS@T/D, PROCESS@T0:T1/D or PROCESS@T0:T1/D0:D1 (0 <= T0 < T1, "
      "0 < D0 < D1, seconds)";
  const auto slash = text.rfind('/');
  if (slash == std::string::npos || slash + 1 == text.size()) throw std::invalid_argument(expected);
  StopSpec s;
  try {
    s.when = ParseKillSpec(text.substr(0, slash));
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument(expected);
  }
  const std::string durations = text.substr(slash + 1);
  const auto colon = durations.find(':');
  if (colon == std::string::npos) {
    if (!ParseSeconds(durations, &s.d0) || !(s.d0 > 0)) throw std::invalid_argument(expected);
    s.d1 = s.d0;
  } else if (!ParseSeconds(durations.substr(0, colon), &s.d0) ||
             !ParseSeconds(durations.substr(colon + 1), &s.d1) || !(s.d0 > 0) || !(s.d1 > s.d0)) {
    throw std::invalid_argument(expected);
  }
  return s;
}

double StopDuration(const StopSpec& stop, int64_t seed) noexcept {
  if (stop.d1 == stop.d0) return stop.d0;
  const double x = static_cast<double>(seed) * 0.7548776662466927;
  return stop.d0 * std::pow(stop.d1 / stop.d0, x - std::floor(x));
}

ScheduledStop ParseScheduledStop(const std::string& text) {
  const std::string expected =
      "--stop " + text + ": expected PROCESS@SECONDS/DURATION, e.g. nmpc@9.5/2 (SECONDS >= 0, DURATION > 0)";
  StopSpec spec;
  try {
    spec = ParseStopSpec(text);
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument(expected);
  }
  if (spec.when.t1 != spec.when.t0 || spec.d1 != spec.d0) throw std::invalid_argument(expected);
  ScheduledStop s;
  s.process = spec.when.process;
  s.at_s = spec.when.t0;
  s.for_s = spec.d0;
  return s;
}

bool StopIfDue(ScheduledStop& stop, double elapsed_s, const StackSnapshot& snapshot) noexcept {
  if (stop.sent || elapsed_s < stop.at_s) return false;
  const int pid = RunningPid(snapshot, stop.process);
  if (pid <= 0 || ::kill(pid, SIGSTOP) != 0) return false;
  stop.sent = true;
  stop.sent_at_s = elapsed_s;
  stop.pid = pid;
  return true;
}

bool ResumeIfDue(ScheduledStop& stop, double elapsed_s, const StackSnapshot& snapshot, bool force) noexcept {
  if (!stop.sent || stop.resumed || (!force && elapsed_s < stop.sent_at_s + stop.for_s)) return false;
  stop.resumed = true;
  bool still_ours = false;
  for (const auto& p : snapshot.processes)
    still_ours |= p.supervised.name == stop.process && p.supervised.pid == stop.pid;
  if (!still_ours) return false;
  if (::kill(stop.pid, SIGCONT) != 0) return false;
  stop.resumed_at_s = elapsed_s;
  return true;
}

}  // namespace locomanip::tools
