// Host-wide DDS domain locks: a stack that talks DDS takes a domain no other stack on the host uses, by
// flock'ing <lock dir>/locomanip-dds-domain-<d>.lock for as long as it runs. The campaign programs
// (tools/bench) take one per episode or trial, the multi-process tests one per test
// (tests/support/dds_domain.hpp), so a campaign, its shards and a test run side by side never share a domain:
// a second LowState writer on a stack's domain changes that stack's outcome (measured).
//
// Header-only on purpose: the tests of every component include it through tests/support, also in builds that
// leave tools/ out (-DLOCOMANIP_COMPONENTS=drivers), where no tools library exists to link.
//
// RT class: setup only.
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <string>

namespace locomanip::tools {

// RTPS port mapping: 7400 + 250 * domain + offsets must stay below 65536.
inline constexpr int kMaxDdsDomain = 232;

// The first domain of [first, last) (and ≤ kMaxDdsDomain) whose lock file in lock_dir this process can flock,
// with the lock's fd in *fd_out: held while the fd is open, released on close or when the process dies.
// Returns -1 (and leaves *fd_out alone) if none is free.
inline int AcquireDomain(int first, int last, const std::string& lock_dir, int* fd_out) {
  for (int d = first; d < last && d <= kMaxDdsDomain; ++d) {
    const std::string path = lock_dir + "/locomanip-dds-domain-" + std::to_string(d) + ".lock";
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      *fd_out = fd;
      return d;
    }
    ::close(fd);
  }
  return -1;
}

// Where the locks live: /run/lock, else /tmp, else the working directory.
inline std::string DefaultLockDir() {
  for (const char* dir : {"/run/lock", "/tmp"})
    if (::access(dir, W_OK | X_OK) == 0) return dir;
  return ".";
}

}  // namespace locomanip::tools
