#include "daemon/runtime/timing_record.hpp"

#include <nlohmann/json.hpp>

#include <cstring>
#include <fstream>
#include <stdexcept>

namespace locomanip::runtime {

LatencyHistogram& TimingRecord::DeclareExtra(int index, const char* name) noexcept {
  auto& extra = extras[static_cast<std::size_t>(index)];
  std::strncpy(extra.name, name, sizeof(extra.name) - 1);
  return extra.histogram;
}

namespace {

nlohmann::json HistogramJson(const LatencyHistogram& h) {
  nlohmann::json bins = nlohmann::json::array();
  for (int b = 0; b < LatencyHistogram::kBins; ++b)
    if (h.bin_count(b) != 0) bins.push_back({LatencyHistogram::BinLower(b), h.bin_count(b)});
  return {{"count", h.count()},        {"p50", h.Quantile(0.5)}, {"p99", h.Quantile(0.99)},
          {"p999", h.Quantile(0.999)}, {"max", h.max()},         {"mean", h.mean()},
          {"bins", std::move(bins)}};
}

}  // namespace

void WriteTimingReport(const TimingRecord& record, const std::string& process, double period_us,
                       const std::string& path) {
  nlohmann::json misses = nlohmann::json::array();
  int last = -1;  // the per-second list ends at the last second with a miss
  for (int s = 0; s < TimingRecord::kMissSeconds; ++s)
    if (record.misses_per_second[static_cast<std::size_t>(s)] != 0) last = s;
  for (int s = 0; s <= last; ++s) misses.push_back(record.misses_per_second[static_cast<std::size_t>(s)]);
  nlohmann::json extras = nlohmann::json::object();
  for (const auto& e : record.extras)
    if (e.name[0] != '\0') extras[e.name] = HistogramJson(e.histogram);
  const nlohmann::json out = {{"process", process},
                              {"period_us", period_us},
                              {"cycles", record.cycles},
                              {"misses", record.misses},
                              {"skipped", record.skipped},
                              {"timeouts", record.timeouts},
                              {"wake_late_us", HistogramJson(record.wake_late_us)},
                              {"cycle_us", HistogramJson(record.cycle_us)},
                              {"misses_per_second", std::move(misses)},
                              {"extras", std::move(extras)}};
  std::ofstream file(path);
  if (!file) throw std::runtime_error("cannot write the timing report " + path);
  file << out.dump(1) << '\n';
  if (!file) throw std::runtime_error("cannot write the timing report " + path);
}

}  // namespace locomanip::runtime
