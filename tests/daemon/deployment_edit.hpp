// Edits of a deployment YAML written by a test (the flow-map `supervisor: {...}` line and a process's `args:
// [...]`), for the lockstep stack tests that must not depend on the supervisor's wall-clock verdicts.
//
// On the lockstep clock a run's behaviour is a function of simulated time only, but the supervisor runs on
// the wall clock: it kills a participant whose heartbeat stood still for hang_timeout_s of wall time, the
// clock master evicts one stalled beyond evict_after_s, a process that has not reported within
// startup_timeout_s faults the stack, and the drivers' and controllers' output gates damp when
// supervisor.status is older than --supervisor-timeout-ms of wall time. A loaded machine stalls processes for
// hundreds of ms (platform.md), so with the defaults the final mode (and the robot's motion) of a lockstep
// test depends on the load. WithoutWallClockVerdicts sets every one of these bounds to 60 s or more: they
// then only bound a real hang, and what the test asserts about the run holds under any load. (config/sim.yaml
// makes the same choice for the output gates, 3 s.)
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

namespace locomanip::test {

// Sets `key: value` in the one-line flow map `supervisor: {...}` (replacing the key's value if present).
inline std::string WithSupervisorOption(std::string yaml, const std::string& key, const std::string& value) {
  const auto open = yaml.find("supervisor: {");
  const auto close = open == std::string::npos ? std::string::npos : yaml.find('}', open);
  if (close == std::string::npos) {
    ADD_FAILURE() << "no one-line `supervisor: {...}` in the deployment:\n" << yaml;
    return yaml;
  }
  const auto at = yaml.find(key + ":", open);
  if (at != std::string::npos && at < close) {
    const auto end = yaml.find_first_of(",}", at);
    yaml.replace(at, end - at, key + ": " + value);
  } else {
    yaml.insert(close, ", " + key + ": " + value);
  }
  return yaml;
}

// Appends `args` to the `args: [...]` of process `name` (adding an args line if it has none).
inline std::string WithProcessArgs(std::string yaml, const std::string& name,
                                   const std::vector<std::string>& args) {
  const std::string header = "  - name: " + name + "\n";
  const auto begin = yaml.find(header);
  if (begin == std::string::npos) {
    ADD_FAILURE() << "no process " << name << " in the deployment:\n" << yaml;
    return yaml;
  }
  const auto next = yaml.find("\n  - name: ", begin + header.size());
  const auto end = next == std::string::npos ? yaml.size() : next + 1;
  std::string quoted;
  for (const auto& a : args) quoted += (quoted.empty() ? "\"" : ", \"") + a + "\"";
  const auto list = yaml.find("    args: [", begin);
  if (list != std::string::npos && list < end) {
    const auto close = yaml.find(']', list);
    yaml.insert(close, (close == list + 11 ? "" : ", ") + quoted);
  } else {
    yaml.insert(end, "    args: [" + quoted + "]\n");
  }
  return yaml;
}

// The supervisor's hang, eviction and start-up bounds, and the output gates' supervisor staleness bound of
// the processes named in `gated`, all set so that they only bound a hang (see the top of this file).
inline std::string WithoutWallClockVerdicts(std::string yaml, const std::vector<std::string>& gated) {
  yaml = WithSupervisorOption(std::move(yaml), "hang_timeout_s", "60");
  yaml = WithSupervisorOption(std::move(yaml), "evict_after_s", "60");
  yaml = WithSupervisorOption(std::move(yaml), "startup_timeout_s", "120");
  for (const auto& p : gated)
    yaml = WithProcessArgs(std::move(yaml), p, {"--supervisor-timeout-ms", "60000"});
  return yaml;
}

}  // namespace locomanip::test
