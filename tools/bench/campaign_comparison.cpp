#include "tools/bench/campaign_comparison.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <tuple>
#include <utility>

#include "tools/common/json_writer.hpp"

namespace locomanip::tools::bench {

namespace {

using EpisodeKey = std::pair<int64_t, int>;  // (seed, repeat)

// The campaign parameters that make two episodes of one (seed, repeat) the same trial.
std::string DescribeSpec(const Episode& e) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%s, %s world, %s clock, %.6g s, %.6g m", e.scenario.c_str(),
                e.world.c_str(), e.clock.c_str(), e.duration_s, e.success_distance_m);
  return buf;
}

bool SameSpec(const Episode& x, const Episode& y) {
  return x.scenario == y.scenario && x.world == y.world && x.clock == y.clock &&
         std::fabs(x.duration_s - y.duration_s) <= 1e-9 &&
         std::fabs(x.success_distance_m - y.success_distance_m) <= 1e-9;
}

std::map<EpisodeKey, const Episode*> OfController(const std::vector<Episode>& episodes,
                                                  const std::string& controller) {
  std::map<EpisodeKey, const Episode*> m;
  for (const Episode& e : episodes)
    if (e.controller == controller) m.emplace(EpisodeKey{e.seed, e.repeat}, &e);  // first line wins
  return m;
}

std::string EpisodeName(const Episode& e) {
  return e.controller + " seed " + std::to_string(e.seed) + " repeat " + std::to_string(e.repeat);
}

// The paired episodes of one controller; false with *error on a pair that is not the same trial.
bool CompareController(const std::string& controller, const std::vector<Episode>& a,
                       const std::vector<Episode>& b, ControllerComparison* out, std::string* error) {
  const auto in_a = OfController(a, controller), in_b = OfController(b, controller);
  std::vector<Episode> paired_a, paired_b;
  ControllerComparison& c = *out;
  c.controller = controller;
  c.paired.first = "a";
  c.paired.second = "b";
  for (const auto& [key, ea] : in_a) {
    const auto it = in_b.find(key);
    if (it == in_b.end()) {
      ++c.unpaired_a;
      continue;
    }
    const Episode& eb = *it->second;
    if (ea->perturbation != eb.perturbation) {
      *error = EpisodeName(*ea) + ": campaign A ran it with perturbation '" + ea->perturbation +
               "', campaign B with '" + eb.perturbation + "': not the same trial";
      return false;
    }
    paired_a.push_back(*ea);
    paired_b.push_back(eb);
    ++c.paired.pairs;
    if (ea->success && eb.success) ++c.paired.both_succeeded;
    if (!ea->success && !eb.success) ++c.paired.both_failed;
    if (ea->success != eb.success) {
      const Episode& failed = ea->success ? eb : *ea;
      ++(ea->success ? c.paired.only_first : c.paired.only_second);
      c.discordant.push_back({key.first, key.second, ea->success, failed.failure, failed.failure_reason});
    }
  }
  for (const auto& [key, eb] : in_b)
    if (!in_a.count(key)) ++c.unpaired_b;
  c.paired.mcnemar_p = McNemarExactP(c.paired.only_first, c.paired.only_second);
  const double goal = paired_a.empty() ? 0 : paired_a.front().success_distance_m;
  c.a = Summarize(controller, paired_a, goal);
  c.b = Summarize(controller, paired_b, goal);
  return true;
}

void WriteSide(JsonWriter& j, const char* name, const CampaignSide& side) {
  j.Key(name).BeginObject().Field("folder", side.folder).Key("variables").Value(side.variables).EndObject();
}

void WriteRate(JsonWriter& j, const std::string& prefix, const ControllerSummary& s) {
  j.Field(prefix + "_successes", s.successes)
      .Field(prefix + "_success_rate", s.success_rate)
      .Field(prefix + "_ci95_low", s.ci95_low)
      .Field(prefix + "_ci95_high", s.ci95_high);
}

}  // namespace

std::vector<ControllerComparison> CompareCampaigns(const std::vector<Episode>& a,
                                                   const std::vector<Episode>& b, std::string* error) {
  if (a.empty() || b.empty()) {
    *error = std::string("campaign ") + (a.empty() ? "A" : "B") + " has no episodes";
    return {};
  }
  for (const auto* side : {&a, &b})
    for (const Episode& e : *side)
      if (!SameSpec(e, a.front())) {
        *error = EpisodeName(e) + " is of another campaign (" + DescribeSpec(e) + ") than " +
                 EpisodeName(a.front()) + " of campaign A (" + DescribeSpec(a.front()) + ")";
        return {};
      }
  std::set<std::string> in_a, in_b;
  for (const Episode& e : a) in_a.insert(e.controller);
  for (const Episode& e : b) in_b.insert(e.controller);
  std::vector<ControllerComparison> out;
  for (const std::string& controller : in_a) {
    if (!in_b.count(controller)) continue;
    ControllerComparison c;
    if (!CompareController(controller, a, b, &c, error)) return {};
    out.push_back(std::move(c));
  }
  if (out.empty()) *error = "the two campaigns have no controller in common";
  return out;
}

std::string ComparisonJson(const CampaignSide& a, const CampaignSide& b,
                           const std::vector<ControllerComparison>& comparisons) {
  JsonWriter j;
  j.BeginObject().Field("bench", "terrain-compare");
  WriteSide(j, "a", a);
  WriteSide(j, "b", b);
  j.Key("controllers").BeginArray();
  for (const ControllerComparison& c : comparisons) {
    j.BeginObject().Field("name", c.controller).Field("pairs", c.paired.pairs);
    WriteRate(j, "a", c.a);
    WriteRate(j, "b", c.b);
    j.Field("both_succeeded", c.paired.both_succeeded)
        .Field("only_a", c.paired.only_first)
        .Field("only_b", c.paired.only_second)
        .Field("both_failed", c.paired.both_failed)
        .Field("mcnemar_p", c.paired.mcnemar_p)
        .Field("unpaired_a", c.unpaired_a)
        .Field("unpaired_b", c.unpaired_b);
    j.Key("discordant").BeginArray();
    for (const DiscordantEpisode& d : c.discordant)
      j.BeginObject()
          .Field("seed", d.seed)
          .Field("repeat", d.repeat)
          .Field("succeeded", d.a_succeeded ? "a" : "b")
          .Field("failure", d.failure)
          .Field("failure_reason", d.failure_reason)
          .EndObject();
    j.EndArray().EndObject();
  }
  j.EndArray().EndObject();
  return j.str();
}

}  // namespace locomanip::tools::bench
