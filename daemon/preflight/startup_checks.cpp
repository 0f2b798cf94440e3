#include "daemon/preflight/startup_checks.hpp"

#include "daemon/preflight/can_check.hpp"
#include "daemon/preflight/clock_check.hpp"
#include "daemon/preflight/cpu_checks.hpp"
#include "daemon/preflight/criticality.hpp"
#include "daemon/preflight/deployment_facts.hpp"
#include "daemon/preflight/network_check.hpp"
#include "daemon/preflight/rt_limits_check.hpp"
#include "daemon/preflight/shm_check.hpp"

namespace locomanip::preflight {

Findings RunLocalChecks(const daemon::DeploymentConfig& config, const Environment& env) {
  const DeploymentFacts facts = GatherFacts(config);
  Findings out{
      CheckRtPriorityLimit(facts, env), CheckMemLockLimit(facts, env), CheckCpusOnline(facts, env),
      CheckCpusIsolated(facts, env),    CheckCpuGovernor(facts, env),  CheckDdsInterface(facts, env),
      CheckCanInterface(facts, env),    CheckClockSync(env),           CheckSharedMemory(facts, env)};
  ApplyMode(&out, facts.production);
  return out;
}

}  // namespace locomanip::preflight
