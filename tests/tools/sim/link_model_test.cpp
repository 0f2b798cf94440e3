// Claims about the link model (world/link_model.hpp) and its delay line: the arrival delay lies in
// [delay, delay + jitter] with the uniform jitter's mean, the loss fraction matches p within the binomial
// standard error, samples never overtake each other even when the jitter exceeds the sample period, and no
// allocation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "alloc_guard.hpp"
#include "config/loader/config_node.hpp"
#include "config/world/world_spec.hpp"
#include "tests/tools/sim/world_stats.hpp"
#include "tools/sim/world/delay_line.hpp"
#include "tools/sim/world/link_model.hpp"

namespace locomanip::sim::world {
namespace {

TEST(SimWorldLink, DelayJitterAndLossMatchTheConfiguration) {
  config::LinkSpec spec;
  spec.delay_ms = 0.3;
  spec.jitter_ms =
      0.4;  // below the 1 ms sample period: the order clamp never binds, the jitter is seen as drawn
  spec.loss_probability = 0.01;
  LinkModel link(spec, 3, Salt::kLowStateLink);
  const int n = 200'000;
  std::vector<double> extra_ms;
  extra_ms.reserve(n);
  int64_t release = 0;
  for (int k = 0; k < n; ++k) {
    const int64_t t = static_cast<int64_t>(k) * 1'000'000;
    if (!link.Offer(t, &release)) continue;
    const double d_ms = static_cast<double>(release - t) * 1e-6;
    ASSERT_GE(d_ms, spec.delay_ms - 1e-6);
    ASSERT_LE(d_ms, spec.delay_ms + spec.jitter_ms + 1e-6);
    extra_ms.push_back(d_ms - spec.delay_ms);
  }
  const double p = static_cast<double>(link.counters().lost) / n;
  const double p_bound = stats::kSigmas * std::sqrt(spec.loss_probability * (1 - spec.loss_probability) / n);
  const stats::Moments m = stats::Measure(extra_ms);
  const double mean_bound = stats::kSigmas * spec.jitter_ms / std::sqrt(12.0 * static_cast<double>(m.n));
  std::printf(
      "link: %d samples, lost %.5f (p %.3f ± %.5f), delay mean %.5f ms (expected %.3f ± %.5f), sd %.5f ms "
      "(uniform %.5f)\n",
      n, p, spec.loss_probability, p_bound, spec.delay_ms + m.mean, spec.delay_ms + spec.jitter_ms / 2,
      mean_bound, std::sqrt(m.variance), spec.jitter_ms / std::sqrt(12.0));
  EXPECT_NEAR(p, spec.loss_probability, p_bound);
  EXPECT_NEAR(m.mean, spec.jitter_ms / 2, mean_bound);
  EXPECT_EQ(link.counters().offered, static_cast<uint64_t>(n));
}

TEST(SimWorldLink, JitterNeverReordersAndTheDelayLineDeliversInOrder) {
  config::LinkSpec spec;
  spec.delay_ms = 1.0;
  spec.jitter_ms = 5.0;  // five sample periods: without the clamp samples would overtake each other
  LinkModel link(spec, 11, Salt::kArmLink);
  auto line = std::make_unique<DelayLine<int, 64>>();
  int64_t release = 0, last = INT64_MIN;
  int next_expected = 0, delivered = 0;
  locomanip::test::AllocationGuard guard;
  for (int k = 0; k < 5000; ++k) {
    const int64_t t = static_cast<int64_t>(k) * 1'000'000;
    ASSERT_TRUE(link.Offer(t, &release));
    ASSERT_GE(release, last);
    ASSERT_GE(release, t + 1'000'000);
    last = release;
    ASSERT_TRUE(line->Push(release, k));
    int v = 0;
    while (line->PopDue(t, &v)) {
      ASSERT_EQ(v, next_expected++);
      ++delivered;
    }
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_GT(delivered, 4990 - 10);
}

TEST(SimWorldLink, DisabledLinkIsTransparent) {
  LinkModel link(config::LinkSpec{}, 1, Salt::kLowStateLink);
  EXPECT_FALSE(link.enabled());
  int64_t release = 0;
  ASSERT_TRUE(link.Offer(5'000'000, &release));
  EXPECT_EQ(release, 5'000'000);
}

}  // namespace
}  // namespace locomanip::sim::world

namespace locomanip::sim::world {
namespace {

// The link cut of the fault bench (`outage_s: [from, to]`): the spec reads it, knows its span, refuses an
// empty or negative one naming the key; a link with only an outage is enabled.
TEST(SimWorldLink, AnOutageIsReadAsAHalfOpenSpanAndAnEmptyOneIsRefused) {
  const std::string head = "name: cut\nsensors:\n  lowstate_link:\n    outage_s: ";
  const config::WorldSpec w = config::ParseWorld(head + "[8, 9.5]\n", "cut.yaml");
  const config::LinkSpec& l = w.sensors.lowstate_link;
  EXPECT_TRUE(l.enabled());
  EXPECT_FALSE(l.InOutage(7'999'999'999));
  EXPECT_TRUE(l.InOutage(8'000'000'000));
  EXPECT_TRUE(l.InOutage(9'499'999'999));
  EXPECT_FALSE(l.InOutage(9'500'000'000));
  EXPECT_FALSE(w.sensors.arm_link.has_outage());
  for (const char* bad : {"[9, 8]", "[-1, 2]", "[3]"}) {
    try {
      config::ParseWorld(head + bad + "\n", "cut.yaml");
      ADD_FAILURE() << bad << " was accepted";
    } catch (const config::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("sensors.lowstate_link.outage_s"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace locomanip::sim::world
