// A process's whole-run timing, for `locomanip bench rt` (tools/bench/rt.py): wake-up lateness and cycle-time
// histograms, the cycles that missed their period and when, and up to three named latency histograms of the
// process's own (the Go2 driver's LowState → LowCmd latency, the WBC's plan age at use).
//
// PeriodicLoop and ArrivalLoop feed it when the process's HealthPublisher carries one (ProcessContext
// attaches one when the environment names a directory, LOCOMANIP_TIMING_DIR), and ProcessContext writes it as
// JSON when the process ends (WriteTimingReport). A miss is a cycle whose body ended after the next cycle's
// due time (an overrun: the loop then skips whole periods, counted in `skipped`).
//
// RT class: OnCycle and Extra(i).Add are @realtime (no allocation); the record is ~0.1 MB, allocated once at
// start-up. WriteTimingReport allocates and does I/O: at exit only.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "daemon/runtime/latency_histogram.hpp"

namespace locomanip::runtime {

struct TimingRecord {
  static constexpr int kMissSeconds = 7200;  // misses per second of run time, for their distribution in time
  static constexpr int kExtras = 3;

  struct NamedHistogram {
    char name[32] = {};
    LatencyHistogram histogram;
  };

  LatencyHistogram wake_late_us;  // woke − due
  LatencyHistogram cycle_us;      // the body's execution time
  std::array<uint32_t, kMissSeconds> misses_per_second{};
  uint64_t cycles = 0;
  uint64_t misses = 0;   // overruns
  uint64_t skipped = 0;  // whole periods skipped after them
  uint64_t timeouts = 0;  // ArrivalLoop: cycles run without their input (it did not come by the deadline)
  int64_t first_due_ns = -1;
  std::array<NamedHistogram, kExtras> extras;

  // One cycle of the loop: its due time, wake time, the body's time, whether it overran (skipping
  // periods), and whether it ran without its input (ArrivalLoop's timeout).
  void OnCycle(int64_t due_ns, int64_t woke_ns, double exec_us, uint64_t skipped_periods,
               bool timed_out = false) noexcept {
    if (first_due_ns < 0) first_due_ns = due_ns;
    ++cycles;
    if (timed_out) ++timeouts;
    wake_late_us.Add(static_cast<double>(woke_ns - due_ns) * 1e-3);
    cycle_us.Add(exec_us);
    if (skipped_periods > 0) {
      ++misses;
      skipped += skipped_periods;
      const int64_t second = (due_ns - first_due_ns) / 1'000'000'000;
      if (second >= 0 && second < kMissSeconds) ++misses_per_second[static_cast<std::size_t>(second)];
    }
  }

  // Names extra histogram `index` (setup only) and returns it.
  LatencyHistogram& DeclareExtra(int index, const char* name) noexcept;
  LatencyHistogram& Extra(int index) noexcept { return extras[static_cast<std::size_t>(index)].histogram; }
};

// Writes `record` as JSON to `path`: {process, period_us, cycles, misses, skipped, timeouts,
// wake_late_us{...}, cycle_us{...}, misses_per_second[...], extras{name: {...}}}, each histogram as {count,
// p50, p99, p999, max, mean, bins: [[lower_us, count], ...] (non-empty bins)}. Throws std::runtime_error
// naming the path on failure.
void WriteTimingReport(const TimingRecord& record, const std::string& process, double period_us,
                       const std::string& path);

}  // namespace locomanip::runtime
