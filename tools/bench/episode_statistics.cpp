#include "tools/bench/episode_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <utility>

#include "tools/bench/terrain_bench.hpp"

namespace locomanip::tools::bench {

namespace {

// SplitMix64 (Steele, Lea, Flood 2014): one 64-bit state step and finaliser; a counter-based stream needs
// nothing else.
uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Uniform in [-bound, bound] from the 53 high bits of the draw (exact in a double on every platform).
double Symmetric(uint64_t bits, double bound) {
  const double u = static_cast<double>(bits >> 11) * 0x1.0p-53;  // [0, 1)
  return bound * (2.0 * u - 1.0);
}

std::string Join(const double* v, int n, const char* format) {
  std::string s;
  char buf[40];
  for (int i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof(buf), format, v[i]);
    if (i) s += ',';
    s += buf;
  }
  return s;
}

}  // namespace

std::string Perturbation::InitialPoseArgument() const {
  const double v[5] = {base_dx_m, base_dy_m, roll_rad, pitch_rad, yaw_rad};
  return Join(v, 5, "%.17g");
}

std::string Perturbation::CommandOffsetArgument() const {
  return Join(&command_offset_s, 1, "%.17g");
}

std::string Perturbation::Describe() const {
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  const double v[6] = {1e3 * base_dx_m,  1e3 * base_dy_m, kDeg * roll_rad,
                       kDeg * pitch_rad, kDeg * yaw_rad,  1e3 * command_offset_s};
  return Join(v, 6, "%.4f");
}

Perturbation DrawPerturbation(int64_t seed, int repeat, const PerturbationBounds& bounds) {
  // One stream per (seed, repeat): the key mixes both so that (s, r) and (s', r') never share a stream.
  const uint64_t key = SplitMix64(static_cast<uint64_t>(seed)) ^
                       SplitMix64(0xA5A5'0000'0000ull + static_cast<uint64_t>(repeat));
  uint64_t counter = SplitMix64(key);
  const auto next = [&counter]() { return counter = SplitMix64(counter); };
  Perturbation p;
  p.base_dx_m = Symmetric(next(), bounds.position_m);
  p.base_dy_m = Symmetric(next(), bounds.position_m);
  p.roll_rad = Symmetric(next(), bounds.angle_rad);
  p.pitch_rad = Symmetric(next(), bounds.angle_rad);
  p.yaw_rad = Symmetric(next(), bounds.angle_rad);
  p.command_offset_s = Symmetric(next(), bounds.command_offset_s);
  return p;
}

double McNemarExactP(int64_t b, int64_t c) {
  const int64_t n = b + c;
  if (n <= 0) return 1.0;
  const int64_t k = std::min(b, c);
  // P(X ≤ k), X ~ Binomial(n, 1/2), summed in log space (2^-n underflows beyond n ≈ 1074).
  const double log_half_n = -static_cast<double>(n) * std::log(2.0);
  const double log_n_fact = std::lgamma(static_cast<double>(n) + 1.0);
  double tail = 0;
  for (int64_t i = 0; i <= k; ++i) {
    const double log_term = log_n_fact - std::lgamma(static_cast<double>(i) + 1.0) -
                            std::lgamma(static_cast<double>(n - i) + 1.0) + log_half_n;
    tail += std::exp(log_term);
  }
  return std::min(1.0, 2.0 * tail);
}

PairedComparison ComparePaired(const std::vector<Episode>& episodes, const std::string& first,
                               const std::string& second) {
  std::map<std::pair<int64_t, int>, bool> a, b;
  for (const Episode& e : episodes) {
    if (e.controller == first) a[{e.seed, e.repeat}] = e.success;
    if (e.controller == second) b[{e.seed, e.repeat}] = e.success;
  }
  PairedComparison p;
  p.first = first;
  p.second = second;
  for (const auto& [key, first_ok] : a) {
    const auto it = b.find(key);
    if (it == b.end()) continue;
    ++p.pairs;
    const bool second_ok = it->second;
    if (first_ok && second_ok) ++p.both_succeeded;
    if (first_ok && !second_ok) ++p.only_first;
    if (!first_ok && second_ok) ++p.only_second;
    if (!first_ok && !second_ok) ++p.both_failed;
  }
  p.mcnemar_p = McNemarExactP(p.only_first, p.only_second);
  return p;
}

SeedConsistency ConsistencyPerSeed(const std::vector<Episode>& episodes, const std::string& controller) {
  std::map<int64_t, std::pair<int, int>> per_seed;  // seed → (runs, successes)
  for (const Episode& e : episodes) {
    if (e.controller != controller) continue;
    auto& [runs, ok] = per_seed[e.seed];
    ++runs;
    ok += e.success ? 1 : 0;
  }
  SeedConsistency s;
  for (const auto& [seed, counts] : per_seed) {
    ++s.seeds;
    s.max_repeats = std::max(s.max_repeats, counts.first);
    if (counts.second == counts.first)
      ++s.always;
    else if (counts.second == 0)
      ++s.never;
    else
      ++s.mixed;
  }
  return s;
}

}  // namespace locomanip::tools::bench
