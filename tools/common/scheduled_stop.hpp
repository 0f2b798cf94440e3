// A fault injected by `locomanip run --stop PROCESS@SECONDS/DURATION`: at the run's time SECONDS SIGSTOP the
// supervised process PROCESS, and SIGCONT it DURATION seconds later, once. A stopped process is alive but
// silent, the fault a solver stuck in a long solve or a starved process looks like: its readers see its
// outputs age, and the supervisor sees its heartbeat stop (on the wall clock it may kill and restart it: then
// the SIGCONT finds another pid and is not sent). Used for the NMPC's SIGSTOPs of 0.1–5 s (issue #19 point
// 5).
#pragma once

#include <cstdint>
#include <string>

#include "tools/common/scheduled_kill.hpp"
#include "tools/common/stack_snapshot.hpp"

namespace locomanip::tools {

struct ScheduledStop {
  std::string process;    // the deployment's process name
  double at_s = 0.0;      // run time of the SIGSTOP
  double for_s = 0.0;     // how long it stays stopped (> 0)
  bool sent = false;      // SIGSTOP sent
  bool resumed = false;   // SIGCONT sent (or not needed: the process was replaced)
  double sent_at_s = -1;  // the run times they were sent at (the loop polls every millisecond near them)
  double resumed_at_s = -1;
  int pid = -1;
};

// `PROCESS@T/D`, `PROCESS@T0:T1/D` or `PROCESS@T0:T1/D0:D1` (bench terrain --stop): the time as --kill's
// (KillTime: fixed, or a golden-ratio spread over [T0, T1) by seed), the duration fixed or log-uniform over
// [D0, D1) by a second low-discrepancy sequence (frac(seed·0.7548776662), the plastic number's inverse), so
// 20 consecutive seeds cover both the gait's phases and the durations' decades without tying one to the
// other. Throws std::invalid_argument naming the text.
struct StopSpec {
  KillSpec when;
  double d0 = 0.0, d1 = 0.0;
};
StopSpec ParseStopSpec(const std::string& text);
double StopDuration(const StopSpec& stop, int64_t seed) noexcept;

// "nmpc@9.5/2" → {nmpc, 9.5 s, for 2 s} (locomanip run --stop: one time and one duration, no ranges).
ScheduledStop ParseScheduledStop(const std::string& text);

// Sends SIGSTOP when due and the process is running with a pid. Returns true on the poll it is sent.
bool StopIfDue(ScheduledStop& stop, double elapsed_s, const StackSnapshot& snapshot) noexcept;

// Sends SIGCONT once the duration is over, to the pid it stopped if the supervisor still runs that pid under
// the process's name (a replaced process is not signalled: the pid may be anyone's by then). `force`: now,
// whatever the time (the run is ending: nothing is left stopped). Returns true on the poll it is sent.
bool ResumeIfDue(ScheduledStop& stop, double elapsed_s, const StackSnapshot& snapshot,
                 bool force = false) noexcept;

}  // namespace locomanip::tools
