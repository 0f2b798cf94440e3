// Clock synchronisation ("clock.sync"): the kernel's NTP state from adjtimex(2) (modes = 0, no privilege).
// TIME_ERROR or STA_UNSYNC means no synchroniser disciplines the clock: wall-clock stamps of logs, black
// boxes and recordings drift from those of other machines (the controllers themselves run on
// CLOCK_MONOTONIC).
#pragma once

#include "daemon/preflight/environment.hpp"
#include "daemon/preflight/finding.hpp"

namespace locomanip::preflight {

Finding CheckClockSync(const Environment& env);

}  // namespace locomanip::preflight
