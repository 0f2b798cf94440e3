#include "daemon/supervisor/process_command_line.hpp"

#include <sstream>

namespace locomanip::daemon {

namespace {

std::string Text(double value) {
  std::ostringstream s;
  s << value;
  return s.str();
}

}  // namespace

std::vector<std::string> StandardProcessArgs(const DeploymentConfig& config, const ProcessConfig& p) {
  std::vector<std::string> a{"--stack", config.stack, "--name", p.name, "--clock", ToString(config.clock)};
  if (p.rate_hz > 0) a.insert(a.end(), {"--rate", Text(p.rate_hz)});
  a.insert(a.end(), {"--rank", std::to_string(p.rank)});
  a.insert(a.end(), {"--max-clock-skew-ms", Text(config.max_clock_skew_ms)});
  if (p.rt.fifo_priority > 0) a.insert(a.end(), {"--rt-fifo", std::to_string(p.rt.fifo_priority)});
  if (!p.rt.cpus.empty()) {
    std::string cpus;
    for (int c : p.rt.cpus) cpus += (cpus.empty() ? "" : ",") + std::to_string(c);
    a.insert(a.end(), {"--rt-cpus", cpus});
  }
  if (p.rt.lock_memory) a.push_back("--rt-lock-memory");
  if (p.rt.strict) a.push_back("--rt-strict");
  if (p.clock_master && config.clock == ClockKind::kLockstep) {
    int participants = 0;
    for (const auto& q : config.processes) participants += (!q.clock_master && q.rate_hz > 0) ? 1 : 0;
    a.insert(a.end(), {"--lockstep-participants", std::to_string(participants), "--lockstep-evict-after",
                       Text(config.supervisor.evict_after_s), "--lockstep-start-when-armed"});
    if (config.lockstep_stop_at_s > 0) a.insert(a.end(), {"--lockstep-stop-at", Text(config.lockstep_stop_at_s)});
  }
  return a;
}

std::string ResolveProcessExecutable(const std::string& bin_dir, const std::string& executable) {
  if (!executable.empty() && executable[0] == '/') return executable;
  return bin_dir + "/" + executable;
}

std::vector<std::string> ProcessCommandLine(const DeploymentConfig& config, const ProcessConfig& p,
                                            const std::string& bin_dir) {
  std::vector<std::string> argv{ResolveProcessExecutable(bin_dir, p.executable)};
  for (auto& a : StandardProcessArgs(config, p)) argv.push_back(std::move(a));
  argv.insert(argv.end(), p.args.begin(), p.args.end());
  return argv;
}

}  // namespace locomanip::daemon
