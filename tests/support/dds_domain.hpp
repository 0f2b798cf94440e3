// A DDS domain of a test's own, for tests whose robot peers would otherwise pick one from their pid: the
// first free domain of [first, last) under the host-wide locks the benchmark campaigns take
// (tools/common/dds_domain_lock.hpp AcquireDomain), held for the test's lifetime. A pid-derived domain could
// land on a running campaign's episode (they take 140–200) or on a parallel test, and a second LowState
// writer on a stack's domain changes that stack's outcome (measured).
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <string>

#include "tools/common/dds_domain_lock.hpp"

namespace locomanip::test {

class LockedDdsDomain {
 public:
  // Tests keep below the campaigns' 140.
  explicit LockedDdsDomain(int first = 100, int last = 140) {
    const std::string dir = tools::DefaultLockDir();
    domain_ = tools::AcquireDomain(first, last, dir, &fd_);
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
