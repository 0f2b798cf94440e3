// The CPUs the deployment pins its processes to (rt.cpus), in sysfs (<root>/devices/system/cpu):
//  - cpu.online: each pinned CPU exists (`present`) and is `online`, or sched_setaffinity fails;
//  - cpu.isolated: each pinned CPU is in `isolated` (isolcpus=); a warning only, unless the deployment
//    declares require_isolated_cpus: "true";
//  - cpu.governor: cpuN/cpufreq/scaling_governor is `performance` on the pinned CPUs (every online CPU when
//    none is pinned): other governors lower the clock between cycles and lengthen the wake-up. No cpufreq at
//    all (a virtual machine) is not applicable.
#pragma once

#include "daemon/preflight/deployment_facts.hpp"
#include "daemon/preflight/environment.hpp"
#include "daemon/preflight/finding.hpp"

namespace locomanip::preflight {

Finding CheckCpusOnline(const DeploymentFacts& facts, const Environment& env);
Finding CheckCpusIsolated(const DeploymentFacts& facts, const Environment& env);
Finding CheckCpuGovernor(const DeploymentFacts& facts, const Environment& env);

}  // namespace locomanip::preflight
