// The host-wide DDS domain locks (tools/common/dds_domain_lock.hpp) in a private lock folder, so no campaign
// or parallel test can hold the domains these tests take.
#include "tools/common/dds_domain_lock.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace locomanip::tools {
namespace {

namespace fs = std::filesystem;

struct LockFolder {
  std::string path = (fs::temp_directory_path() / ("dds_domain_lock_" + std::to_string(::getpid()))).string();
  LockFolder() { fs::create_directories(path); }
  ~LockFolder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

TEST(DdsDomainLock, EachHolderGetsADomainOfItsOwnAndAClosedLockIsFreeAgain) {
  LockFolder locks;
  int a = -1, b = -1, c = -1;
  EXPECT_EQ(AcquireDomain(10, 12, locks.path, &a), 10);
  EXPECT_EQ(AcquireDomain(10, 12, locks.path, &b), 11) << "10 is held: the next one";
  EXPECT_EQ(AcquireDomain(10, 12, locks.path, &c), -1) << "every domain of the range is held";
  EXPECT_EQ(c, -1);
  EXPECT_TRUE(fs::exists(locks.path + "/locomanip-dds-domain-10.lock"));
  ::close(a);
  EXPECT_EQ(AcquireDomain(10, 12, locks.path, &c), 10) << "a closed lock is free again";
  ::close(b);
  ::close(c);
}

TEST(DdsDomainLock, NoDomainAboveTheRtpsPortLimit) {
  LockFolder locks;
  int fd = -1;
  EXPECT_EQ(AcquireDomain(kMaxDdsDomain + 1, kMaxDdsDomain + 10, locks.path, &fd), -1);
  EXPECT_EQ(AcquireDomain(kMaxDdsDomain, kMaxDdsDomain + 10, locks.path, &fd), kMaxDdsDomain);
  ::close(fd);
}

TEST(DdsDomainLock, AnUnwritableFolderGivesNoDomain) {
  int fd = -1;
  EXPECT_EQ(AcquireDomain(10, 12, "/nonexistent/locks", &fd), -1);
  EXPECT_EQ(::access(DefaultLockDir().c_str(), W_OK | X_OK), 0) << DefaultLockDir();
}

}  // namespace
}  // namespace locomanip::tools
