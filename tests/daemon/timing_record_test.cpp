// The whole-run timing record of `locomanip bench rt`: the histogram's bins and quantiles, the miss
// accounting and its distribution in time, the JSON report, and the periodic loop feeding it through the
// health record.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

#include "../ipc/test_stack.hpp"
#include "daemon/runtime/health_publisher.hpp"
#include "daemon/runtime/latency_histogram.hpp"
#include "daemon/runtime/periodic_loop.hpp"
#include "daemon/runtime/timing_record.hpp"

namespace locomanip::runtime {
namespace {

TEST(LatencyHistogram, BinsAre1usThen10usThen1msThenOverflow) {
  EXPECT_EQ(LatencyHistogram::BinOf(0.0), 0);
  EXPECT_EQ(LatencyHistogram::BinOf(999.9), 999);
  EXPECT_EQ(LatencyHistogram::BinOf(1000.0), 1000);
  EXPECT_EQ(LatencyHistogram::BinOf(1015.0), 1001);
  EXPECT_EQ(LatencyHistogram::BinOf(9999.9), 1899);
  EXPECT_EQ(LatencyHistogram::BinOf(10000.0), 1900);
  EXPECT_EQ(LatencyHistogram::BinOf(999999.0), LatencyHistogram::kBins - 2);
  EXPECT_EQ(LatencyHistogram::BinOf(5e6), LatencyHistogram::kBins - 1);
  for (int b = 0; b + 1 < LatencyHistogram::kBins; ++b) {
    EXPECT_EQ(LatencyHistogram::BinOf(LatencyHistogram::BinLower(b)), b) << b;
    EXPECT_LT(LatencyHistogram::BinLower(b), LatencyHistogram::BinUpper(b)) << b;
  }
  EXPECT_TRUE(std::isinf(LatencyHistogram::BinUpper(LatencyHistogram::kBins - 1)));
}

TEST(LatencyHistogram, QuantilesAreTheUpperEdgeOfTheirBinCappedAtTheMax) {
  LatencyHistogram h;
  EXPECT_EQ(h.Quantile(0.99), 0.0);
  for (int i = 0; i < 990; ++i) h.Add(10.5);  // bin [10, 11)
  for (int i = 0; i < 9; ++i) h.Add(2500.0);  // bin [2500, 2510)
  h.Add(40000.2);                             // bin [40, 41) ms: the max
  EXPECT_EQ(h.count(), 1000u);
  EXPECT_DOUBLE_EQ(h.Quantile(0.5), 11.0);
  EXPECT_DOUBLE_EQ(h.Quantile(0.99), 11.0);  // the 990th sample
  EXPECT_DOUBLE_EQ(h.Quantile(0.995), 2510.0);
  EXPECT_DOUBLE_EQ(h.Quantile(0.999), 2510.0);  // the 999th
  EXPECT_DOUBLE_EQ(h.Quantile(1.0), 40000.2);   // the bin's edge would be 41000: capped at the exact max
  EXPECT_DOUBLE_EQ(h.max(), 40000.2);
  EXPECT_NEAR(h.mean(), (990 * 10.5 + 9 * 2500.0 + 40000.2) / 1000, 1e-9);
}

TEST(LatencyHistogram, NegativeAndNanSamplesCountAsZero) {
  LatencyHistogram h;
  h.Add(-5.0);
  h.Add(std::nan(""));
  EXPECT_EQ(h.count(), 2u);
  EXPECT_EQ(h.bin_count(0), 2u);
  EXPECT_EQ(h.max(), 0.0);
}

TEST(TimingRecord, CountsMissesAndWhenTheyHappened) {
  auto r = std::make_unique<TimingRecord>();
  const int64_t period = 2'000'000;  // 500 Hz
  const int64_t start = 7'000'000'000;
  for (int k = 0; k < 1500; ++k) {  // 3 s
    const int64_t due = start + k * period;
    const bool miss = k == 10 || k == 600 || k == 601;  // at 0.02 s, 1.2 s, 1.202 s
    r->OnCycle(due, due + 20'000, miss ? 2500.0 : 300.0, miss ? 1 : 0);
  }
  EXPECT_EQ(r->cycles, 1500u);
  EXPECT_EQ(r->misses, 3u);
  EXPECT_EQ(r->skipped, 3u);
  EXPECT_EQ(r->misses_per_second[0], 1u);
  EXPECT_EQ(r->misses_per_second[1], 2u);
  EXPECT_EQ(r->misses_per_second[2], 0u);
  EXPECT_DOUBLE_EQ(r->wake_late_us.Quantile(0.99), 20.0);  // the bin [20, 21) capped at the max
  EXPECT_DOUBLE_EQ(r->cycle_us.max(), 2500.0);
}

TEST(TimingRecord, ReportHasTheHistogramsTheMissesAndTheExtras) {
  auto r = std::make_unique<TimingRecord>();
  for (int k = 0; k < 100; ++k) r->OnCycle(k * 1'000'000, k * 1'000'000 + 5'000, 100.0, k == 50 ? 2 : 0);
  r->DeclareExtra(1, "end_to_end_us").Add(640.0);
  const std::string path = ::testing::TempDir() + "/timing_report_test.json";
  WriteTimingReport(*r, "wbc", 2000.0, path);
  std::ifstream file(path);
  const nlohmann::json j = nlohmann::json::parse(file);
  EXPECT_EQ(j["process"], "wbc");
  EXPECT_EQ(j["period_us"], 2000.0);
  EXPECT_EQ(j["cycles"], 100);
  EXPECT_EQ(j["misses"], 1);
  EXPECT_EQ(j["skipped"], 2);
  EXPECT_EQ(j["misses_per_second"], nlohmann::json::array({1}));
  EXPECT_EQ(j["wake_late_us"]["p99"], 5.0);
  EXPECT_EQ(j["wake_late_us"]["bins"], nlohmann::json::parse("[[5.0, 100]]"));
  EXPECT_EQ(j["cycle_us"]["count"], 100);
  ASSERT_TRUE(j["extras"].contains("end_to_end_us"));
  EXPECT_EQ(j["extras"]["end_to_end_us"]["max"], 640.0);
  EXPECT_EQ(j["extras"].size(), 1u);  // undeclared extras are left out
  std::remove(path.c_str());
}

TEST(TimingRecord, AnUnwritablePathIsAnErrorNamingIt) {
  auto r = std::make_unique<TimingRecord>();
  try {
    WriteTimingReport(*r, "wbc", 2000.0, "/nonexistent-dir/x.json");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.json"), std::string::npos) << e.what();
  }
}

// A clock the test drives: WaitUntil jumps to the due time, the body adds execution time.
class SteppedClock final : public Clock {
 public:
  int64_t Now() const noexcept override { return now; }
  WaitStatus WaitUntil(int64_t t) noexcept override {
    if (t > now) now = t + late;
    return WaitStatus::kOk;
  }
  bool simulated() const noexcept override { return true; }
  int64_t now = 0;
  int64_t late = 0;
};

TEST(TimingRecord, ThePeriodicLoopFeedsTheRecordAttachedToItsHealth) {
  test::TestStack stack;
  HealthPublisher health(stack.name(), "p", 1000);
  auto record = std::make_unique<TimingRecord>();
  health.AttachTiming(record.get());
  SteppedClock clock;
  clock.late = 30;  // every wake-up 30 ns late
  PeriodicLoop loop(clock, 1000, &health);
  int n = 0;
  loop.Run([&](const CycleInfo& c) {
    if (c.index == 3) clock.now += 2500;  // one overrun of 2.5 periods
    return ++n == 10 ? CycleAction::kStop : CycleAction::kContinue;
  });
  EXPECT_EQ(record->cycles, 10u);
  EXPECT_EQ(record->misses, loop.overruns());
  EXPECT_EQ(record->skipped, loop.skipped());
  EXPECT_EQ(record->misses, 1u);
  EXPECT_EQ(record->wake_late_us.count(), 10u);
  EXPECT_EQ(record->wake_late_us.bin_count(0), 10u);  // 0.03 µs
}

}  // namespace
}  // namespace locomanip::runtime
