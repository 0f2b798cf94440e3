// The resource limits real-time set-up needs (daemon/runtime/rt_setup.hpp): RLIMIT_RTPRIO for SCHED_FIFO at
// the highest priority the deployment asks for, and an unlimited RLIMIT_MEMLOCK when it locks memory
// (mlockall of every current and future page cannot fit a finite bound known in advance). A process with
// CAP_SYS_NICE (CAP_IPC_LOCK) is not bound by the first (second) limit: root on the robot, or a unit granting
// it.
//
// The limits read are this process's: the supervisor's own at its start-up (systemd's LimitRTPRIO= and
// LimitMEMLOCK=, which its children inherit), the shell's for `locomanip check`.
#pragma once

#include "daemon/preflight/deployment_facts.hpp"
#include "daemon/preflight/environment.hpp"
#include "daemon/preflight/finding.hpp"

namespace locomanip::preflight {

inline constexpr int kCapIpcLock = 14;
inline constexpr int kCapSysNice = 23;

Finding CheckRtPriorityLimit(const DeploymentFacts& facts, const Environment& env);  // "rt.rtprio"
Finding CheckMemLockLimit(const DeploymentFacts& facts, const Environment& env);     // "rt.memlock"

}  // namespace locomanip::preflight
