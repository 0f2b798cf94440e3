#include "daemon/preflight/criticality.hpp"

#include <set>

namespace locomanip::preflight {
namespace {

enum class Weight { kAlways, kProduction, kNever };

Weight WeightOf(const std::string& check) {
  static const std::set<std::string> always{"config", "config.processes", "shm", "dds.lowcmd_writers"};
  static const std::set<std::string> production{"rt.rtprio",    "rt.memlock",    "cpu.online",
                                                "cpu.isolated", "dds.interface", "dds.lowstate",
                                                "can.interface"};
  if (always.count(check)) return Weight::kAlways;
  if (production.count(check)) return Weight::kProduction;
  return Weight::kNever;
}

bool IsRealTime(const std::string& check) {
  return check.rfind("rt.", 0) == 0 || check.rfind("cpu.", 0) == 0;
}

}  // namespace

void ApplyMode(Findings* findings, bool production) {
  for (Finding& f : *findings) {
    if (!production && f.status == Status::kProblem && IsRealTime(f.check)) {
      f.status = Status::kWarning;
      f.detail += " (a warning in a simulation deployment, as its real-time settings are)";
    }
    const Weight w = WeightOf(f.check);
    f.critical =
        f.status == Status::kProblem && (w == Weight::kAlways || (w == Weight::kProduction && production));
  }
}

std::string ArmBlocker(const Findings& findings) {
  for (const Finding& f : findings)
    if (f.critical)
      return "preflight " + f.check + ": " + f.detail + (f.fix.empty() ? "" : " (fix: " + f.fix + ")");
  return "";
}

}  // namespace locomanip::preflight
