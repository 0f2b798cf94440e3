#include "daemon/preflight/cpu_checks.hpp"

#include <filesystem>

#include "daemon/preflight/cpu_list.hpp"

namespace locomanip::preflight {
namespace {

std::string CpuDir(const Environment& env) {
  return env.sysfs_root + "/devices/system/cpu";
}

// A CPU list file of sysfs; false (and *why) when missing or malformed.
bool ReadCpuList(const Environment& env, const std::string& name, std::set<int>* out, std::string* why) {
  const std::string path = CpuDir(env) + "/" + name;
  std::string text;
  if (!ReadTextFile(path, &text)) {
    *why = "cannot read " + path;
    return false;
  }
  auto cpus = ParseCpuList(text);
  if (!cpus) {
    *why = path + " holds \"" + text + "\", not a CPU list";
    return false;
  }
  *out = *cpus;
  return true;
}

std::set<int> Pinned(const DeploymentFacts& f) {
  std::set<int> cpus;
  for (const auto& [cpu, who] : f.pinned_cpus) cpus.insert(cpu);
  return cpus;
}

// "CPU 5 (nmpc, supervisor)" for each CPU in `cpus`.
std::string Owners(const DeploymentFacts& f, const std::set<int>& cpus) {
  std::string out;
  for (int cpu : cpus) {
    std::string who;
    if (auto it = f.pinned_cpus.find(cpu); it != f.pinned_cpus.end())
      for (const auto& w : it->second) who += (who.empty() ? "" : ", ") + w;
    out += (out.empty() ? "" : "; ") + std::string("CPU ") + std::to_string(cpu) +
           (who.empty() ? "" : " (" + who + ")");
  }
  return out;
}

}  // namespace

Finding CheckCpusOnline(const DeploymentFacts& f, const Environment& env) {
  Finding r{"cpu.online"};
  const std::set<int> pinned = Pinned(f);
  if (pinned.empty()) {
    r.status = Status::kNotApplicable;
    r.detail = "the deployment pins no process to a CPU (rt.cpus)";
    return r;
  }
  std::set<int> present, online;
  std::string why;
  if (!ReadCpuList(env, "present", &present, &why) || !ReadCpuList(env, "online", &online, &why)) {
    r.status = Status::kCannotCheck;
    r.detail = why;
    return r;
  }
  std::set<int> missing, offline;
  for (int c : pinned) {
    if (!present.count(c)) {
      missing.insert(c);
    } else if (!online.count(c)) {
      offline.insert(c);
    }
  }
  if (missing.empty() && offline.empty()) {
    r.detail = "pinned CPUs " + FormatCpuList(pinned) + ": online (online: " + FormatCpuList(online) + ")";
    return r;
  }
  r.status = Status::kProblem;
  const std::string machine =
      "this machine has CPUs " + FormatCpuList(present) + ", online " + FormatCpuList(online);
  if (!missing.empty()) {
    r.detail = Owners(f, missing) + ": no such CPU (" + machine + ")";
    r.fix = "change rt.cpus (or the variable it uses, e.g. nmpc_cpus / stack_cpus) in " + f.source_path +
            " to CPUs of " + FormatCpuList(online);
  }
  if (!offline.empty()) {
    r.detail += (r.detail.empty() ? "" : "; ") + Owners(f, offline) + ": offline (" + machine + ")";
    std::string fix;
    for (int c : offline)
      fix += (fix.empty() ? "" : "; ") + std::string("echo 1 > /sys/devices/system/cpu/cpu") +
             std::to_string(c) + "/online";
    r.fix += (r.fix.empty() ? "" : "; or ") + ("bring them online: " + fix);
  }
  return r;
}

Finding CheckCpusIsolated(const DeploymentFacts& f, const Environment& env) {
  Finding r{"cpu.isolated"};
  const std::set<int> pinned = Pinned(f);
  if (pinned.empty()) {
    r.status = Status::kNotApplicable;
    r.detail = "the deployment pins no process to a CPU (rt.cpus)";
    return r;
  }
  std::set<int> isolated;
  std::string why;
  if (!ReadCpuList(env, "isolated", &isolated, &why)) {
    r.status = Status::kCannotCheck;
    r.detail = why;
    return r;
  }
  std::set<int> shared;
  for (int c : pinned)
    if (!isolated.count(c)) shared.insert(c);
  if (shared.empty()) {
    r.detail =
        "pinned CPUs " + FormatCpuList(pinned) + ": isolated (isolated: " + FormatCpuList(isolated) + ")";
    return r;
  }
  r.status = f.require_isolated_cpus ? Status::kProblem : Status::kWarning;
  r.detail = Owners(f, shared) + ": not isolated, the scheduler puts other tasks there (isolated: " +
             (isolated.empty() ? std::string("none") : FormatCpuList(isolated)) + ")" +
             (f.require_isolated_cpus ? "; the deployment sets require_isolated_cpus" : "");
  const std::string list = FormatCpuList(shared);
  r.fix = "isolate them: add isolcpus=" + list + " nohz_full=" + list + " rcu_nocbs=" + list +
          " to GRUB_CMDLINE_LINUX in /etc/default/grub, run update-grub and reboot (or keep other services "
          "off them "
          "with CPUAffinity= in /etc/systemd/system.conf)";
  return r;
}

Finding CheckCpuGovernor(const DeploymentFacts& f, const Environment& env) {
  Finding r{"cpu.governor"};
  std::set<int> cpus = Pinned(f);
  std::string which = "the pinned CPUs";
  if (cpus.empty()) {
    std::string why;
    if (!ReadCpuList(env, "online", &cpus, &why)) {
      r.status = Status::kCannotCheck;
      r.detail = why;
      return r;
    }
    which = "the online CPUs (none is pinned)";
  }
  std::set<int> without, slow;
  std::string governors;
  for (int c : cpus) {
    const std::string path = CpuDir(env) + "/cpu" + std::to_string(c) + "/cpufreq/scaling_governor";
    std::string g;
    if (!ReadTextFile(path, &g)) {
      without.insert(c);
      continue;
    }
    governors += (governors.empty() ? "" : ", ") + std::string("cpu") + std::to_string(c) + " " + g;
    if (g != "performance") slow.insert(c);
  }
  if (without.size() == cpus.size()) {
    r.status = Status::kNotApplicable;
    r.detail = "no cpufreq in sysfs for CPUs " + FormatCpuList(cpus) + ", " + which +
               ": no frequency scaling to set (a virtual machine, or a CPU without it)";
    return r;
  }
  if (slow.empty()) {
    r.detail = which + ": " + governors;
    return r;
  }
  r.status = Status::kProblem;
  r.detail =
      which + ": " + governors + ": not performance (the clock drops between cycles, wake-ups take longer)";
  std::string cpu_paths;
  for (int c : slow)
    cpu_paths += " /sys/devices/system/cpu/cpu" + std::to_string(c) + "/cpufreq/scaling_governor";
  r.fix =
      "cpupower frequency-set -g performance (Debian package linux-cpupower), or `echo performance | tee" +
      cpu_paths + "`; at every boot: a oneshot unit running it";
  return r;
}

}  // namespace locomanip::preflight
