// A fault injected by `locomanip run --kill PROCESS@SECONDS`: at the run's time SECONDS (simulated on the
// lockstep clock, since the start otherwise) SIGKILL the supervised process PROCESS, once. The supervisor
// then does what it does with a dead process (restart, fault). Used to measure the NMPC loss (issue #19 point
// 5) and, later, the fault bench.
#pragma once

#include <cstdint>
#include <string>

#include "tools/common/stack_snapshot.hpp"

namespace locomanip::tools {

struct ScheduledKill {
  std::string process;  // the deployment's process name
  double at_s = 0.0;    // run time of the kill
  bool done = false;
  double done_at_s = -1;  // the run time it was sent at (the snapshot's; the loop polls every 100 ms)
  int pid = -1;
};

// `PROCESS@T` or `PROCESS@T0:T1` (bench terrain --kill): each episode kills PROCESS at T, or with a range at
// T0 + (T1 − T0)·frac(seed·0.6180339887): deterministic per seed, and consecutive seeds spread evenly over
// the range (the golden-ratio sequence), so over the gait's phases too. Throws std::invalid_argument naming
// the text.
struct KillSpec {
  std::string process;
  double t0 = 0.0, t1 = 0.0;
};
KillSpec ParseKillSpec(const std::string& text);
double KillTime(const KillSpec& kill, int64_t seed) noexcept;

// "nmpc@9.5" → {nmpc, 9.5} (locomanip run --kill: one time, no range). Throws std::invalid_argument naming
// the text and what is expected.
ScheduledKill ParseScheduledKill(const std::string& text);

// The pid of the supervised process `name` if the supervisor shows it running, else -1 (what --kill and
// --stop signal).
int RunningPid(const StackSnapshot& snapshot, const std::string& name) noexcept;

// Sends the kill when due and the process is running with a pid. Returns true on the cycle it is sent.
bool KillIfDue(ScheduledKill& kill, double elapsed_s, const StackSnapshot& snapshot) noexcept;

}  // namespace locomanip::tools
