// `locomanip bench robustness`: one trial's result (judged from its run's summary.json), its JSON line in
// OUT/trials.jsonl (written as each trial ends, read back on --resume), and the suite-level results: the
// summary JSON and the Markdown report (scenario × controller → pass / largest value found). No processes
// here.
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "tools/bench/robustness_suite.hpp"

namespace locomanip::tools::bench {

struct Trial {
  std::string suite, controller;
  std::string trial;        // "run" (a plain suite) or "b00", "b01", ... (the bisection's trials in order)
  std::string fingerprint;  // Suite::fingerprint of the inputs it ran
  bool bisect = false;
  std::string parameter;        // bisect: the scenario path, e.g. pushes[0].force_n[1]
  double value = NAN;           // bisect: the parameter value of this trial
  std::string report_name;      // bisect: e.g. impulse_Ns
  double reported_value = NAN;  // value × report scale
  bool pass = false;
  // The first criterion that failed (empty on pass): its key, the summary's value, one sentence.
  std::string failed_key, failed_value, failed_reason;
  std::string failures;  // every failed criterion's sentence, "; "-separated
  bool fell = false, faulted = false;
  std::string fault_reason;
  double distance_m = NAN, sim_time_s = NAN, wall_time_s = NAN;
  std::string final_state_hash;
  std::string run_dir;  // relative to the output folder
};

// Judges one finished run. `summary` = OUT/summary.json of `locomanip run` (its keys + the simulator's).
// Returns nullopt with *error when the run is not a valid trial (no simulator keys, set-up error,
// interrupted, a wall-clock supervisor fault on an overloaded machine, cut short without a fault): an
// infrastructure error, run again on
// --resume, never a controller result.
std::optional<Trial> JudgeTrial(const Suite& suite, const std::string& controller,
                                const std::string& trial_id, double value, const record::Json& summary,
                                std::string* error);

std::string TrialToJson(const Trial& t);  // one line, no newline
std::optional<Trial> TrialFromJson(const std::string& line, std::string* error);
// Every well-formed line of trials.jsonl; malformed ones are described in *warnings and skipped.
std::vector<Trial> ReadTrials(const std::string& path, std::vector<std::string>* warnings);

// The trials of `suite` × `controller` with the suite's current fingerprint.
std::vector<Trial> TrialsOf(const std::vector<Trial>& all, const Suite& suite, const std::string& controller);
// The trial of a bisection at `value` (exact up to 1e-9 relative: the values are recomputed on resume), if
// run.
const Trial* FindBisectTrial(const std::vector<Trial>& trials, double value);

// One cell of the report: a suite run with one controller.
struct CellResult {
  std::string suite, controller;
  bool bisect = false;
  int trials = 0;          // trials with a result
  int trials_planned = 0;  // 1, or BisectionTrialCount
  bool complete = false;   // every trial needed has a result
  // Plain suites: pass, and the first failure.
  bool pass = false;
  std::string failed_reason, run_dir;
  double distance_m = NAN;
  // Bisection: the bracket. largest_pass = lo (NaN when low failed or was never run), smallest_fail = the
  // lowest failing value seen (NaN: none failed, the search bound was never crossed).
  BisectionState state;
  double largest_pass = NAN, smallest_fail = NAN;
  double largest_pass_reported = NAN, smallest_fail_reported = NAN;
  // The largest value tried such that every value tried up to it passed: the figure to quote, equal to
  // largest_pass unless a value below it failed (state.monotonic false).
  double all_pass_up_to = NAN, all_pass_up_to_reported = NAN;
  std::string smallest_fail_reason;
};
CellResult Summarize(const Suite& suite, const std::string& controller, const std::vector<Trial>& all);

// summary.json: {"bench": "robustness", "suites": [{name, description, file, kind, criteria, bisect?,
// "controllers": [cell...]}], "all_plain_suites_passed", "complete", + extra (raw JSON values)}.
std::string RobustnessSummaryJson(const std::vector<Suite>& suites,
                                  const std::vector<std::string>& controllers, const std::vector<Trial>& all,
                                  const std::vector<std::pair<std::string, std::string>>& extra);
// report.md: a table scenario × controller, then the criteria and the bisection brackets.
std::string RobustnessReportMarkdown(const std::vector<Suite>& suites,
                                     const std::vector<std::string>& controllers,
                                     const std::vector<Trial>& all, const std::string& header_note);

// The controllers a suite runs under --controller `selection` ("" = the suite's list, "both" = decomposition
// and kinocentroidal, else one name): the suite's list filtered.
std::vector<std::string> SelectControllers(const Suite& suite, const std::string& selection);

}  // namespace locomanip::tools::bench
