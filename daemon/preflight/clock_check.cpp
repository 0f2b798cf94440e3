#include "daemon/preflight/clock_check.hpp"

#include <sys/timex.h>

#include <cstring>

namespace locomanip::preflight {
namespace {

const char* StateName(int state) {
  switch (state) {
    case TIME_OK:
      return "TIME_OK";
    case TIME_INS:
      return "TIME_INS";
    case TIME_DEL:
      return "TIME_DEL";
    case TIME_OOP:
      return "TIME_OOP";
    case TIME_WAIT:
      return "TIME_WAIT";
    case TIME_ERROR:
      return "TIME_ERROR";
    default:
      return "unknown";
  }
}

std::string Seconds(long us) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3f s", static_cast<double>(us) / 1e6);
  return buf;
}

}  // namespace

Finding CheckClockSync(const Environment& env) {
  Finding r{"clock.sync"};
  const ClockSyncState s = env.clock_sync();
  if (s.error != 0) {
    r.status = Status::kCannotCheck;
    r.detail = std::string("adjtimex failed: ") + std::strerror(s.error);
    return r;
  }
  const bool unsync = (s.status & STA_UNSYNC) != 0;
  const std::string state = std::string("adjtimex: ") + StateName(s.state) +
                            (unsync ? ", STA_UNSYNC set" : "") + ", max error " + Seconds(s.maxerror_us);
  if (s.state == TIME_ERROR || unsync) {
    r.status = Status::kWarning;
    r.detail = state + ": the system clock is not synchronised";
    r.fix =
        "run a time synchroniser: `systemctl enable --now systemd-timesyncd` (NTP servers in "
        "/etc/systemd/timesyncd.conf) or `apt install chrony`; `timedatectl` then shows 'System clock "
        "synchronized: yes'";
    return r;
  }
  r.detail = state + ", estimated error " + Seconds(s.esterror_us) + ": synchronised";
  return r;
}

}  // namespace locomanip::preflight
