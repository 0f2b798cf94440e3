#include "tools/common/scheduled_kill.hpp"

#include <signal.h>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace locomanip::tools {

ScheduledKill ParseScheduledKill(const std::string& text) {
  const auto at = text.rfind('@');
  const std::string expected = "--kill " + text + ": expected PROCESS@SECONDS, e.g. nmpc@9.5";
  if (at == std::string::npos || at == 0 || at + 1 == text.size()) throw std::invalid_argument(expected);
  ScheduledKill k;
  k.process = text.substr(0, at);
  const std::string number = text.substr(at + 1);
  char* end = nullptr;
  k.at_s = std::strtod(number.c_str(), &end);
  if (end != number.c_str() + number.size() || !std::isfinite(k.at_s) || k.at_s < 0)
    throw std::invalid_argument(expected + " (SECONDS a number >= 0)");
  return k;
}

bool KillIfDue(ScheduledKill& kill, double elapsed_s, const StackSnapshot& snapshot) noexcept {
  if (kill.done || elapsed_s < kill.at_s) return false;
  for (const auto& p : snapshot.processes) {
    if (kill.process != p.supervised.name) continue;
    if (p.supervised.state != ipc::SupervisedState::kRunning || p.supervised.pid <= 0) return false;
    if (::kill(p.supervised.pid, SIGKILL) != 0) return false;
    kill.done = true;
    kill.done_at_s = elapsed_s;
    kill.pid = p.supervised.pid;
    return true;
  }
  return false;
}

}  // namespace locomanip::tools
