// A fixed-size latency histogram in microseconds, for whole-run percentiles of a real-time loop (wake-up
// lateness, cycle time, end-to-end latency) where CycleStats (cycle_stats.hpp) only keeps the last 1024
// samples.
//
// Bins: 1 µs wide below 1 ms, 10 µs to 10 ms, 1 ms to 1 s, then one overflow bin. So p99 of a 500 Hz loop's
// wake-up (tens of µs) is resolved to 1 µs, a multi-ms stall still to 10 µs, and a 10 min run at 500 Hz
// (3·10⁵ samples) fits a uint32 per bin. Quantile() returns the upper edge of the bin that holds the quantile
// (conservative by at most one bin width); max and mean are exact.
//
// RT class: Add is @realtime (no allocation, O(1)); the object is ~23 kB, so keep it off small stacks.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace locomanip::runtime {

class LatencyHistogram {
 public:
  static constexpr int kFineBins = 1000;                                   // [0, 1000) µs, 1 µs wide
  static constexpr int kMediumBins = 900;                                  // [1, 10) ms, 10 µs wide
  static constexpr int kCoarseBins = 990;                                  // [10, 1000) ms, 1 ms wide
  static constexpr int kBins = kFineBins + kMediumBins + kCoarseBins + 1;  // + overflow (≥ 1 s)

  void Add(double us) noexcept {
    if (!(us >= 0.0)) us = 0.0;  // NaN and the (impossible) negative lateness land in bin 0
    ++counts_[static_cast<std::size_t>(BinOf(us))];
    ++count_;
    sum_ += us;
    max_ = std::max(max_, us);
  }

  uint64_t count() const noexcept { return count_; }
  double max() const noexcept { return max_; }
  double mean() const noexcept { return count_ ? sum_ / static_cast<double>(count_) : 0.0; }
  uint32_t bin_count(int bin) const noexcept { return counts_[static_cast<std::size_t>(bin)]; }

  // Upper edge (µs) of the bin holding the q-quantile (0 ≤ q ≤ 1), capped at the exact max; 0 when empty.
  double Quantile(double q) const noexcept {
    if (count_ == 0) return 0.0;
    const double rank = std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(count_));
    const uint64_t want = std::max<uint64_t>(1, static_cast<uint64_t>(rank));
    uint64_t seen = 0;
    for (int b = 0; b < kBins; ++b) {
      seen += counts_[static_cast<std::size_t>(b)];
      if (seen >= want) return std::min(BinUpper(b), max_);
    }
    return max_;
  }

  // The bin edges in µs (the overflow bin's upper edge is infinite).
  static double BinLower(int b) noexcept {
    if (b < kFineBins) return b;
    if (b < kFineBins + kMediumBins) return 1000.0 + 10.0 * (b - kFineBins);
    if (b < kBins - 1) return 10000.0 + 1000.0 * (b - kFineBins - kMediumBins);
    return 1e6;
  }
  static double BinUpper(int b) noexcept { return b < kBins - 1 ? BinLower(b + 1) : INFINITY; }

  static int BinOf(double us) noexcept {
    if (us < 1000.0) return static_cast<int>(us);
    if (us < 10000.0) return kFineBins + static_cast<int>((us - 1000.0) / 10.0);
    if (us < 1e6) return kFineBins + kMediumBins + static_cast<int>((us - 10000.0) / 1000.0);
    return kBins - 1;
  }

 private:
  std::array<uint32_t, kBins> counts_{};
  uint64_t count_ = 0;
  double sum_ = 0.0;
  double max_ = 0.0;
};

}  // namespace locomanip::runtime
