// LOCOMANIP_DEMAND (daemon/runtime/log.hpp), the channel for broken invariants: a holding condition costs
// nothing and a broken one aborts the process with the file, the line, the condition and the message on
// stderr (the supervisor then sees the process die and applies its fault response). Its users: wbc_cycle.cpp
// (the QP runs only with a plan).
#include <gtest/gtest.h>

#include "daemon/runtime/log.hpp"

namespace locomanip::runtime {
namespace {

int Checked(int x) {
  LOCOMANIP_DEMAND(x > 0, "x must be positive here");
  return 2 * x;
}

TEST(Demand, AHoldingInvariantPassesThrough) {
  EXPECT_EQ(Checked(3), 6);
}

TEST(DemandDeathTest, ABrokenInvariantAbortsNamingTheConditionAndTheMessage) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(Checked(-1),
               "FATAL .*demand_test.cpp:[0-9]+: invariant 'x > 0' broken: x must be positive here");
}

}  // namespace
}  // namespace locomanip::runtime
