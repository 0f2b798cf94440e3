// Two campaigns of the same episodes, one with a change and one without (a controller option on and off, two
// builds): did the change help, hurt, or do nothing we can tell? `locomanip bench terrain compare A B`.
//
// The comparison is paired, per controller, on (seed, repeat): a perturbed repeat is a function of (seed,
// repeat) only (episode_statistics.hpp), so both campaigns met exactly the same terrain, start and command
// onset, and the change is the only difference. McNemar's exact test on the discordant pairs answers whether
// the change moved the success rate; the discordant episodes themselves are listed, because a change that
// saves three episodes and loses two others is a different statement from one that saves one.
//
// Pure functions, no I/O: terrain_compare_command.cpp reads the folders and prints.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tools/bench/episode_statistics.hpp"
#include "tools/bench/terrain_bench.hpp"

namespace locomanip::tools::bench {

// One episode the two campaigns disagree on.
struct DiscordantEpisode {
  int64_t seed = 0;
  int repeat = 0;
  bool a_succeeded = false;  // else b succeeded
  std::string failure;       // the failing side's failure kind (tilt, low_base, body_contact, fault, short)
  std::string failure_reason;
};

struct ControllerComparison {
  std::string controller;
  // first = "a", second = "b": only_first = episodes only campaign A succeeded in.
  PairedComparison paired;
  ControllerSummary a, b;                     // each campaign's summary over the paired episodes only
  std::vector<DiscordantEpisode> discordant;  // sorted by (seed, repeat)
  int64_t unpaired_a = 0, unpaired_b = 0;     // episodes of this controller without a partner
};

// Per controller present in both campaigns (in name order). Returns an empty vector with *error set when the
// two are not campaigns of the same episodes: a different scenario, world, clock, duration or success
// distance, or a paired episode whose perturbation differs (a campaign of another repeat scheme).
std::vector<ControllerComparison> CompareCampaigns(const std::vector<Episode>& a,
                                                   const std::vector<Episode>& b, std::string* error);

// Where a campaign came from, as its summary.json says ("variables": the --var values it ran with, null when
// the folder has no summary).
struct CampaignSide {
  std::string folder;
  record::Json variables;
};

// {"bench": "terrain-compare", "a": {folder, variables}, "b": {...}, "controllers": [{name, pairs,
// a_successes, a_success_rate, a_ci95_low, a_ci95_high, b_… the same, both_succeeded, only_a, only_b,
// both_failed, mcnemar_p, unpaired_a, unpaired_b, discordant: [{seed, repeat, succeeded: "a"|"b", failure,
// failure_reason}]}]}.
std::string ComparisonJson(const CampaignSide& a, const CampaignSide& b,
                           const std::vector<ControllerComparison>& comparisons);

}  // namespace locomanip::tools::bench
