// A DDS domain of a test's own, for tests whose robot peers would otherwise pick one from their pid: the
// first free domain of [first, last) under the host-wide locks the benchmark campaigns take (the same lock
// files as tools/bench/campaign_process.cpp AcquireDomain: <lock dir>/locomanip-dds-domain-N.lock, flock'ed),
// held for the test's lifetime. A pid-derived domain could land on a running campaign's episode (they take
// 140–200) or on a parallel test, and a second LowState writer on a stack's domain changes that stack's
// outcome (measured). Self-contained (this header does not need the bench library, which some builds leave
// out).
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <string>

namespace locomanip::test {

class LockedDdsDomain {
 public:
  // Tests keep below the campaigns' 140.
  explicit LockedDdsDomain(int first = 100, int last = 140) {
    const std::string dir = ::access("/run/lock", W_OK | X_OK) == 0 ? "/run/lock" : "/tmp";
    for (int d = first; d < last && domain_ < 0; ++d) {
      const std::string path = dir + "/locomanip-dds-domain-" + std::to_string(d) + ".lock";
      const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
      if (fd < 0) continue;
      if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
        fd_ = fd;
        domain_ = d;
      } else {
        ::close(fd);
      }
    }
    EXPECT_GE(domain_, 0) << "no free DDS domain in [" << first << ", " << last << ") (locks in " << dir
                          << ")";
  }
  ~LockedDdsDomain() {
    if (fd_ >= 0) ::close(fd_);
  }
  LockedDdsDomain(const LockedDdsDomain&) = delete;
  LockedDdsDomain& operator=(const LockedDdsDomain&) = delete;
  int id() const noexcept { return domain_; }

 private:
  int fd_ = -1;
  int domain_ = -1;
};

}  // namespace locomanip::test
