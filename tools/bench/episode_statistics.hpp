// What turns a campaign's outcomes into statements that hold up (issue 18, "Statistics that hold up"):
//
// - Perturbed repeats. One seed is one floating-point path: a seed can flip with the build CPU's rounding.
// With
//   `bench terrain --repeats K` (K > 1) every seed runs K times, each with a tiny seeded perturbation of the
//   initial pose (±1 mm in x and y, ±0.2° in roll, pitch and yaw) and of the command onset (the teleop script
//   shifted by ±5 ms), so a seed's success is a probability estimated from K paths. The draw is a function of
//   (seed, repeat) only: both controllers meet the same perturbation, which keeps the comparison paired.
// - The paired comparison: McNemar's exact test on the (seed, repeat) pairs both controllers ran.
//
// Pure functions, no I/O; terrain_bench.cpp writes them into summary.json.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace locomanip::tools::bench {

struct Episode;

// ---- perturbed repeats
// ---------------------------------------------------------------------------------------

struct PerturbationBounds {
  double position_m = 1e-3;                                 // ± on the initial base x and y
  double angle_rad = 0.2 * 3.14159265358979323846 / 180.0;  // ± on the initial roll, pitch and yaw
  double command_offset_s = 5e-3;                           // ± on the onset of the scripted command
};

struct Perturbation {
  double base_dx_m = 0, base_dy_m = 0;
  double roll_rad = 0, pitch_rad = 0, yaw_rad = 0;
  double command_offset_s = 0;  // > 0: the command starts later

  // The simulator's --initial-perturbation value: "dx,dy,roll,pitch,yaw" (m, rad), 17 significant digits.
  std::string InitialPoseArgument() const;
  // The teleop's --time-offset value (s), 17 significant digits.
  std::string CommandOffsetArgument() const;
  // "dx_mm,dy_mm,roll_deg,pitch_deg,yaw_deg,onset_ms" with 4 decimals: what an episode line records.
  std::string Describe() const;
};

// Repeat `repeat` (≥ 0) of `seed`: each component uniform in ±its bound, from a counter-based generator
// (SplitMix64 of seed and repeat; integer arithmetic, the same on every CPU). Deterministic.
Perturbation DrawPerturbation(int64_t seed, int repeat, const PerturbationBounds& bounds = {});

// ---- the paired comparison
// -----------------------------------------------------------------------------------

// Two-sided exact McNemar test: the discordant pairs b (only the first succeeded) and c (only the second)
// under H0 b ~ Binomial(b + c, 1/2); p = min(1, 2 · P(X ≤ min(b, c))). 1 when there is no discordant pair.
double McNemarExactP(int64_t b, int64_t c);

struct PairedComparison {
  std::string first, second;  // controller names
  int64_t pairs = 0;          // (seed, repeat) both ran
  int64_t both_succeeded = 0, only_first = 0, only_second = 0, both_failed = 0;
  double mcnemar_p = 1.0;
};

// Pairs the episodes of `first` and `second` on (seed, repeat); episodes of one controller without a partner
// are left out.
PairedComparison ComparePaired(const std::vector<Episode>& episodes, const std::string& first,
                               const std::string& second);

// Per seed, over its repeats: how many seeds always, never, or only sometimes succeeded (one controller).
struct SeedConsistency {
  int64_t seeds = 0, always = 0, never = 0, mixed = 0;
  int max_repeats = 0;  // the most repeats any seed has
};
SeedConsistency ConsistencyPerSeed(const std::vector<Episode>& episodes, const std::string& controller);

}  // namespace locomanip::tools::bench
