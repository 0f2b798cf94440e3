// record::JsonNumber: a double as the summaries print it, to a chosen number of significant digits.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "record/json.hpp"

namespace locomanip::record {
namespace {

TEST(JsonNumber, RoundsToItsSignificantDigitsAndPrintsTheShortestText) {
  EXPECT_EQ(DumpJson(JsonNumber(0.1 + 0.2)), "0.3");
  EXPECT_EQ(DumpJson(JsonNumber(11.361234567890123, 9)), "11.3612346");
  EXPECT_EQ(DumpJson(JsonNumber(11.361234567890123)), "11.3612345679");
  EXPECT_EQ(DumpJson(JsonNumber(0.2899999, 6)), "0.29");
  EXPECT_EQ(DumpJson(JsonNumber(1.0 / 3.0, 17)), DumpJson(Json(1.0 / 3.0))) << "17: every digit";
}

TEST(JsonNumber, IntegralValuesPrintWithoutAFractionBelowTenToTheDigits) {
  EXPECT_EQ(DumpJson(JsonNumber(2.0)), "2");
  EXPECT_EQ(DumpJson(JsonNumber(123456.0, 6)), "123456");
  EXPECT_EQ(DumpJson(JsonNumber(-0.0)), "-0.0") << "the sign of a zero is kept";
  // 1234567 to 6 digits is 1.23457e6: not below 10^6, so a double (as %.6g reads back).
  EXPECT_TRUE(JsonNumber(1234567.0, 6).is_number_float());
  EXPECT_DOUBLE_EQ(JsonNumber(1234567.0, 6).get<double>(), 1234570.0);
}

TEST(JsonNumber, NonFiniteIsNullAndDigitsOutOfRangeAreClamped) {
  EXPECT_TRUE(JsonNumber(std::numeric_limits<double>::quiet_NaN()).is_null());
  EXPECT_TRUE(JsonNumber(-std::numeric_limits<double>::infinity(), 9).is_null());
  EXPECT_EQ(DumpJson(JsonNumber(0.123456, 0)), "0.1");            // 1 digit
  EXPECT_EQ(DumpJson(JsonNumber(0.1, 40)), DumpJson(Json(0.1)));  // 17 digits
}

}  // namespace
}  // namespace locomanip::record
