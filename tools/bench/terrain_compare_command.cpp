#include "tools/bench/terrain_compare_command.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "tools/bench/campaign_comparison.hpp"
#include "tools/bench/campaign_process.hpp"
#include "tools/bench/terrain_bench.hpp"

namespace fs = std::filesystem;

namespace locomanip::tools::bench {

namespace {

constexpr const char* kProg = "locomanip bench terrain compare";

// A campaign folder (or its episodes.jsonl): its episodes and, from its summary.json, its --var values.
bool ReadSide(const std::string& arg, std::vector<Episode>* episodes, CampaignSide* side) {
  const bool is_dir = fs::is_directory(arg);
  const std::string path = is_dir ? arg + "/episodes.jsonl" : arg;
  if (!fs::exists(path)) {
    std::fprintf(stderr, "%s: %s does not exist (expected a campaign folder or its episodes.jsonl)\n", kProg,
                 path.c_str());
    return false;
  }
  std::vector<std::string> warnings;
  *episodes = ReadEpisodes(path, &warnings);
  for (const auto& w : warnings) std::fprintf(stderr, "%s: warning: %s\n", kProg, w.c_str());
  // A bare "episodes.jsonl" is in the current folder: its summary.json is "./summary.json", not
  // "/summary.json".
  const std::string parent = fs::path(arg).parent_path().string();
  side->folder = is_dir ? arg : (parent.empty() ? "." : parent);
  side->variables = nullptr;
  std::string error;
  const std::string summary = ReadFile(side->folder + "/summary.json");
  if (summary.empty()) return true;
  if (const auto j = ParseJsonObject(summary, &error); j && j->contains("variables"))
    side->variables = (*j)["variables"];
  else if (!j)
    std::fprintf(stderr, "%s: warning: %s/summary.json: %s (variables unknown)\n", kProg,
                 side->folder.c_str(), error.c_str());
  return true;
}

std::string VariablesText(const record::Json& v) {
  if (v.is_null()) return "unknown (no summary.json)";
  if (!v.is_array() || v.empty()) return "none";
  std::string s;
  for (const auto& item : v)
    s += (s.empty() ? "" : ", ") + (item.is_string() ? item.get<std::string>() : item.dump());
  return s;
}

std::string Rate(const ControllerSummary& s) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%d (%.1f %%) [%.1f, %.1f]", s.successes, 100 * s.success_rate,
                100 * s.ci95_low, 100 * s.ci95_high);
  return buf;
}

void PrintHuman(const CampaignSide& a, const CampaignSide& b, const std::vector<ControllerComparison>& all) {
  std::printf("A: %s (variables: %s)\nB: %s (variables: %s)\n", a.folder.c_str(),
              VariablesText(a.variables).c_str(), b.folder.c_str(), VariablesText(b.variables).c_str());
  std::printf("%-14s %6s  %-26s %-26s %6s %7s %7s %8s  %s\n", "controller", "pairs",
              "A success [Wilson 95 %]", "B success [Wilson 95 %]", "both", "only A", "only B", "neither",
              "McNemar exact p");
  for (const ControllerComparison& c : all)
    std::printf("%-14s %6lld  %-26s %-26s %6lld %7lld %7lld %8lld  %.3g\n", c.controller.c_str(),
                static_cast<long long>(c.paired.pairs), Rate(c.a).c_str(), Rate(c.b).c_str(),
                static_cast<long long>(c.paired.both_succeeded), static_cast<long long>(c.paired.only_first),
                static_cast<long long>(c.paired.only_second), static_cast<long long>(c.paired.both_failed),
                c.paired.mcnemar_p);
  for (const ControllerComparison& c : all) {
    for (const DiscordantEpisode& d : c.discordant)
      std::printf("  %s seed %lld repeat %d: only %s succeeded; %s failed: %s\n", c.controller.c_str(),
                  static_cast<long long>(d.seed), d.repeat, d.a_succeeded ? "A" : "B",
                  d.a_succeeded ? "B" : "A",
                  d.failure_reason.empty() ? d.failure.c_str() : d.failure_reason.c_str());
    if (c.unpaired_a || c.unpaired_b)
      std::printf("  %s: %lld episodes only in A, %lld only in B (left out)\n", c.controller.c_str(),
                  static_cast<long long>(c.unpaired_a), static_cast<long long>(c.unpaired_b));
  }
}

}  // namespace

int CompareCommand(int argc, char** argv) {
  CLI::App app{
      "locomanip bench terrain compare: the same episodes in two campaigns (e.g. a change off in A, on in "
      "B), "
      "paired per controller on (seed, repeat), with McNemar's exact test"};
  std::string dir_a, dir_b, json_out;
  bool json = false;
  app.add_option("a", dir_a, "campaign A: a folder with episodes.jsonl, or the file")->required();
  app.add_option("b", dir_b, "campaign B")->required();
  app.add_flag("--json", json, "print the comparison JSON on stdout instead of the table");
  app.add_option("--out", json_out, "also write the comparison JSON to this file");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  std::vector<Episode> a, b;
  CampaignSide side_a, side_b;
  if (!ReadSide(dir_a, &a, &side_a) || !ReadSide(dir_b, &b, &side_b)) return 2;
  std::string error;
  const auto comparisons = CompareCampaigns(a, b, &error);
  if (comparisons.empty()) {
    std::fprintf(stderr, "%s: %s and %s: %s\n", kProg, dir_a.c_str(), dir_b.c_str(), error.c_str());
    return 2;
  }
  const std::string text = ComparisonJson(side_a, side_b, comparisons);
  if (!json_out.empty() && !WriteFileAtomic(json_out, text + "\n")) {
    std::fprintf(stderr, "%s: cannot write %s\n", kProg, json_out.c_str());
    return 2;
  }
  if (json)
    std::printf("%s\n", text.c_str());
  else
    PrintHuman(side_a, side_b, comparisons);
  return 0;
}

}  // namespace locomanip::tools::bench
