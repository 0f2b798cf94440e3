// fuzz_campaign_json: the campaign programs' JSON readers (tools/bench, on nlohmann-json through
// record/json.hpp): ParseJsonObject (strict and lenient, the reader of summary.json / sim_summary.json /
// episode lines), EpisodeFromJson and ReadEpisodes (episodes.jsonl), TrialFromJson and ReadTrials
// (trials.jsonl), ClassifyEpisode (the document as the simulator's and the run's summary), RestartedProcesses
// / NotAControllerResult on a parsed run summary, and Summarize / SummaryJson over the episodes read. Input:
// any bytes (one document, or a .jsonl file for the Read* functions). Properties (beyond no crash / no
// sanitizer report):
//   1. What strict parsing accepts, lenient parsing accepts with the same members.
//   2. An episode / trial line that reads back writes out (EpisodeToJson / TrialToJson) to a line that reads
//      back too, with the same text fields, and writing that again gives the same line (idempotent).
#include <cstdint>
#include <string>
#include <vector>

#include "tests/fuzz/fuzz_common.hpp"
#include "tools/bench/robustness_results.hpp"
#include "tools/bench/terrain_bench.hpp"

namespace {

using namespace locomanip::tools::bench;

void CheckEpisode(const std::string& line) {
  std::string error;
  const auto e = EpisodeFromJson(line, &error);
  if (!e) return;
  const std::string j1 = EpisodeToJson(*e);
  const auto e2 = EpisodeFromJson(j1, &error);
  FUZZ_CHECK(e2.has_value(), "EpisodeToJson wrote a line EpisodeFromJson rejects (%s): %s", error.c_str(),
             j1.c_str());
  FUZZ_CHECK(e2->seed == e->seed && e2->controller == e->controller && e2->scenario == e->scenario &&
                 e2->world == e->world && e2->clock == e->clock && e2->failure == e->failure &&
                 e2->success == e->success && e2->faulted == e->faulted && e2->run_dir == e->run_dir,
             "episode fields changed through EpisodeToJson: %s", j1.c_str());
  const std::string j2 = EpisodeToJson(*e2);
  FUZZ_CHECK(j1 == j2, "EpisodeToJson not idempotent:\n  %s\n  %s", j1.c_str(), j2.c_str());
}

void CheckTrial(const std::string& line) {
  std::string error;
  const auto t = TrialFromJson(line, &error);
  if (!t) return;
  const std::string j1 = TrialToJson(*t);
  const auto t2 = TrialFromJson(j1, &error);
  FUZZ_CHECK(t2.has_value(), "TrialToJson wrote a line TrialFromJson rejects (%s): %s", error.c_str(),
             j1.c_str());
  FUZZ_CHECK(t2->suite == t->suite && t2->controller == t->controller && t2->trial == t->trial &&
                 t2->fingerprint == t->fingerprint && t2->pass == t->pass && t2->bisect == t->bisect,
             "trial fields changed through TrialToJson: %s", j1.c_str());
  const std::string j2 = TrialToJson(*t2);
  FUZZ_CHECK(j1 == j2, "TrialToJson not idempotent:\n  %s\n  %s", j1.c_str(), j2.c_str());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);

  std::string error;
  const auto strict = ParseJsonObject(text, &error);
  const auto lenient = ParseJsonObject(text, &error, /*lenient=*/true);
  if (strict) {
    FUZZ_CHECK(lenient.has_value(), "strict parse accepts, lenient rejects: %s", error.c_str());
    FUZZ_CHECK(*strict == *lenient, "strict and lenient parses differ");
  }
  if (lenient) {
    // The document as the simulator's summary and as the run's summary of one episode, with a straight
    // 30 s series (rows every 20 ms) for the fall lookup.
    static const Series series = [] {
      Series s;
      for (int i = 0; i <= 1500; ++i) {
        s.t.push_back(0.02 * i);
        s.x.push_back(0.01 * i);
        s.z.push_back(0.3);
        s.roll.push_back(0.0);
        s.pitch.push_back(0.0);
        s.solve_ms.push_back(0.5);
      }
      return s;
    }();
    const CampaignSpec spec;
    for (const Series* sp : {&series, static_cast<const Series*>(nullptr)}) {
      const auto e = ClassifyEpisode(7, "decomposition", spec, *lenient, *lenient, sp, &error);
      if (e) (void)EpisodeToJson(*e);
    }
    (void)RestartedProcesses(*lenient);
    (void)NotAControllerResult(true, Text(*lenient, "fault_reason"), *lenient);
    (void)Number(*lenient, "distance_m");
    (void)NumberText(*lenient, "distance_m");
    (void)Bool(*lenient, "success");
  }
  CheckEpisode(text);
  CheckTrial(text);

  // The same bytes as a .jsonl file.
  static locomanip::fuzz::MemFile file("fuzz_jsonl");
  file.Write(data, size);
  std::vector<std::string> warnings;
  const std::vector<Episode> episodes = ReadEpisodes(file.path(), &warnings);
  (void)ReadTrials(file.path(), &warnings);
  if (!episodes.empty()) {
    const CampaignSpec spec;
    (void)Summarize(episodes.front().controller, episodes, spec.success_distance_m);
    (void)SummaryJson(spec, episodes, {});
  }
  return 0;
}
