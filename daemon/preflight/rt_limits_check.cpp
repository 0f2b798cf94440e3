#include "daemon/preflight/rt_limits_check.hpp"

#include <cerrno>
#include <cstring>

namespace locomanip::preflight {
namespace {

// Where limits come from, for the fix texts: the unit for the supervisor, limits.d for a login shell.
constexpr const char* kUnitHint = "systemd/locomanip.service sets LimitRTPRIO=95 and LimitMEMLOCK=infinity";

std::string Join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::string LimitText(rlim_t v) {
  return v == RLIM_INFINITY ? "unlimited" : std::to_string(v);
}

// 0 capability known absent, 1 present, -1 unknown.
int HasCapability(const Environment& env, int cap) {
  uint64_t caps = 0;
  if (!ReadEffectiveCapabilities(env, &caps)) return -1;
  return (caps >> cap) & 1u ? 1 : 0;
}

}  // namespace

Finding CheckRtPriorityLimit(const DeploymentFacts& f, const Environment& env) {
  Finding r{"rt.rtprio"};
  if (f.max_fifo_priority <= 0) {
    r.status = Status::kNotApplicable;
    r.detail = "the deployment asks for no SCHED_FIFO priority (rt.fifo_priority)";
    return r;
  }
  const std::string want = "SCHED_FIFO priority " + std::to_string(f.max_fifo_priority) + " (" +
                           f.max_fifo_owner + "'s rt.fifo_priority)";
  struct rlimit lim {};
  if (env.get_rlimit(RLIMIT_RTPRIO, &lim) != 0) {
    r.status = Status::kCannotCheck;
    r.detail = std::string("getrlimit(RLIMIT_RTPRIO) failed: ") + std::strerror(errno);
    return r;
  }
  const bool enough =
      lim.rlim_cur == RLIM_INFINITY || lim.rlim_cur >= static_cast<rlim_t>(f.max_fifo_priority);
  if (enough) {
    r.detail = "RLIMIT_RTPRIO " + LimitText(lim.rlim_cur) + " allows " + want;
    return r;
  }
  const int nice = HasCapability(env, kCapSysNice);
  if (nice == 1) {
    r.detail = "RLIMIT_RTPRIO is " + LimitText(lim.rlim_cur) + ", below " + want +
               ", but this process has CAP_SYS_NICE, which overrides the limit";
    return r;
  }
  r.status = Status::kProblem;
  r.detail = "RLIMIT_RTPRIO is " + LimitText(lim.rlim_cur) + (nice == 0 ? " and no CAP_SYS_NICE" : "") +
             ": SCHED_FIFO is refused for " + want;
  r.fix = "raise RLIMIT_RTPRIO to at least " + std::to_string(f.max_fifo_priority) +
          ": under systemd LimitRTPRIO=95 in the unit (" + kUnitHint +
          "); for a login shell a line '<user> - rtprio 95' in /etc/security/limits.d/99-locomanip.conf and "
          "log in "
          "again; for this shell `prlimit --pid $$ --rtprio=95` (as root)";
  return r;
}

Finding CheckMemLockLimit(const DeploymentFacts& f, const Environment& env) {
  Finding r{"rt.memlock"};
  if (f.lock_memory_owners.empty()) {
    r.status = Status::kNotApplicable;
    r.detail = "the deployment locks no memory (rt.lock_memory)";
    return r;
  }
  const std::string who = "rt.lock_memory of " + Join(f.lock_memory_owners);
  struct rlimit lim {};
  if (env.get_rlimit(RLIMIT_MEMLOCK, &lim) != 0) {
    r.status = Status::kCannotCheck;
    r.detail = std::string("getrlimit(RLIMIT_MEMLOCK) failed: ") + std::strerror(errno);
    return r;
  }
  if (lim.rlim_cur == RLIM_INFINITY) {
    r.detail = "RLIMIT_MEMLOCK unlimited: mlockall for " + who;
    return r;
  }
  const std::string bytes = std::to_string(lim.rlim_cur) + " bytes";
  const int lock = HasCapability(env, kCapIpcLock);
  if (lock == 1) {
    r.detail = "RLIMIT_MEMLOCK is " + bytes +
               ", but this process has CAP_IPC_LOCK, which overrides the limit (" + who + ")";
    return r;
  }
  r.status = Status::kProblem;
  r.detail = "RLIMIT_MEMLOCK is " + bytes + (lock == 0 ? " and no CAP_IPC_LOCK" : "") +
             ": mlockall(MCL_CURRENT|" + "MCL_FUTURE) for " + who + " fails once the process outgrows it";
  r.fix = std::string("make RLIMIT_MEMLOCK unlimited: under systemd LimitMEMLOCK=infinity in the unit (") +
          kUnitHint +
          "); for a login shell '<user> - memlock unlimited' in /etc/security/limits.d/99-locomanip.conf; "
          "for this shell `prlimit --pid $$ --memlock=unlimited` (as root)";
  return r;
}

}  // namespace locomanip::preflight
