// What the preflight checks read of the machine, injectable so that a test can set up each misconfiguration:
// the sysfs and procfs roots (a fake tree of files), the resource limits, the kernel's clock state, the
// shared-memory directory and its free space, the network interfaces and whether the kernel has SocketCAN.
// Environment::Real() is the machine the process runs on; start from it and replace what a test fakes (a
// default-constructed Environment has no queries).
#pragma once

#include <sys/resource.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace locomanip::preflight {

// adjtimex(2) with modes = 0: the kernel's view of clock synchronisation.
struct ClockSyncState {
  int error = 0;         // errno of a failed query; 0 when the fields below are valid
  int state = 0;         // the return value: TIME_OK, TIME_INS, ..., TIME_ERROR
  int status = 0;        // timex.status (STA_UNSYNC, STA_PLL, ...)
  long maxerror_us = 0;  // timex.maxerror
  long esterror_us = 0;  // timex.esterror
};

// One network interface as getifaddrs(3) reports it.
struct NetInterface {
  std::string name;
  bool up = false;       // IFF_UP: administratively up
  bool running = false;  // IFF_RUNNING: carrier (an unplugged cable clears it)
  struct Ipv4 {
    uint32_t address = 0;  // host byte order
    int prefix = 0;
  };
  std::vector<Ipv4> ipv4;
};

struct Environment {
  std::string sysfs_root = "/sys";
  std::string procfs_root = "/proc";  // <root>/self/status: the effective capabilities (CapEff)
  std::string shm_dir = "/dev/shm";   // where shm_open(3) puts POSIX shared memory on Linux
  std::function<int(int resource, struct rlimit* limit)> get_rlimit;
  std::function<ClockSyncState()> clock_sync;
  // Free bytes for an unprivileged writer of `dir` (statvfs f_bavail · f_frsize); false with errno set on
  // error.
  std::function<bool(const std::string& dir, uint64_t* bytes)> free_bytes;
  std::function<std::vector<NetInterface>()> interfaces;
  // socket(AF_CAN, SOCK_RAW, CAN_RAW): 0 when the kernel has SocketCAN, else the errno (EAFNOSUPPORT here).
  std::function<int()> can_socket_errno;

  static Environment Real();
};

// The real queries Environment::Real() uses, for tests that replace only some.
ClockSyncState QueryClockSync();
bool StatvfsFreeBytes(const std::string& dir, uint64_t* bytes);
std::vector<NetInterface> ListInterfaces();
int ProbeCanSocket();

// Effective capabilities from <procfs_root>/self/status; false when unreadable.
bool ReadEffectiveCapabilities(const Environment& env, uint64_t* caps);
// Whole file as text without the trailing newline; false when it cannot be read.
bool ReadTextFile(const std::string& path, std::string* text);

}  // namespace locomanip::preflight
