// `locomanip bench robustness`: the robustness scenarios of issue #7 (unknown payload, push recovery, cart,
// payload sweep, ...). This header is the part that needs no process: the suite file
// (config/robustness/*.yaml, format in config/robustness/README.md) with rich set-up errors, the parameter
// path into a scenario YAML and the modified copy a bisection trial runs, the pass criteria checked on a
// run's summary.json, and the bisection itself as a pure function of the results so far (deterministic, so a
// resumed search replays the same values).
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "tools/bench/terrain_bench.hpp"  // record::Json

namespace locomanip::tools::bench {

// One condition on the run's summary.json (a JSON object, tools/sim/README.md and `locomanip run`'s own
// keys).
struct Criterion {
  std::string key;
  // equals: a bool, a number or a string, compared by kind (equals_text: as the suite wrote it); else a range
  // [min, max] (either side optional).
  std::optional<record::Json> equals;
  std::string equals_text;
  std::optional<double> min, max;
  std::string Describe() const;  // "fell == false", "distance_m >= 10", "1 <= distance_m <= 5"
};

struct CriterionResult {
  bool pass = false;
  std::string value;   // the summary's value ("9.67", "true", a string unquoted, "missing")
  std::string reason;  // empty on pass, else "distance_m = 9.67 < min 10"
};
CriterionResult CheckCriterion(const Criterion& c, const record::Json& summary);

// A step of a parameter path: a mapping key or a sequence index ("pushes[0].force_n[1]" = pushes, 0, force_n,
// 1).
using PathStep = std::variant<std::string, std::size_t>;
// Parses a path; throws std::invalid_argument naming the position of the problem.
std::vector<PathStep> ParseParameterPath(const std::string& path);

// The scenario YAML text with the number at `path` replaced by `value` (the rest as yaml-cpp re-emits it:
// comments are dropped). Throws std::invalid_argument naming the first step that does not exist or is not a
// number.
std::string ScenarioWithParameter(const std::string& yaml_text, const std::vector<PathStep>& path,
                                  double value);
// The number at `path` in the YAML text (throws std::invalid_argument like ScenarioWithParameter).
double ParameterValue(const std::string& yaml_text, const std::vector<PathStep>& path);

struct Bisection {
  std::string parameter;  // as written
  std::vector<PathStep> path;
  std::string report_name;   // e.g. impulse_Ns
  double report_scale = 1;   // reported value = parameter × scale
  double low = 0, high = 0;  // low: expected to pass (checked first when check_low); high: the upper bound
  double resolution = 1;     // stop when high − low ≤ resolution
  bool check_low = true;
  // After the search, this many values evenly spaced strictly between low and the largest pass are run too: a
  // bisection assumes that everything below a pass passes, and a push's outcome is not monotonic in its
  // impulse (session 18: an end-effector push of 10 N·s survived, 5 and 7.5 fell).
  int verify_below = 3;
};

struct Suite {
  std::string file;  // the suite YAML (absolute)
  std::string name, description;
  std::string scenario, teleop;  // absolute paths, ${config_dir} / ${suite_dir} expanded
  double duration_s = 0;
  std::string gait;  // trot | stand
  std::vector<std::string> controllers;
  std::vector<Criterion> pass;
  std::optional<Bisection> bisect;
  // FNV-1a of the suite, scenario and teleop file texts: a resumed folder reuses only results of the same
  // inputs.
  std::string fingerprint;
};

// Loads and validates a suite. `config_dir` is what ${config_dir} expands to (the deployment's folder,
// config/). Throws config::ConfigError with file, line, key path, value and expectation (a missing scenario
// file, a parameter path the scenario does not have, low ≥ high, an unknown key, ...).
Suite LoadSuite(const std::string& path, const std::string& config_dir);

// The suite name rule: [A-Za-z0-9_-]+ (it names folders and report rows).
bool ValidSuiteName(const std::string& name);

// ---- bisection
// ------------------------------------------------------------------------------------------------------

// Where a search stands given the results known so far. `known(value)` returns the pass/fail of a trial at
// that parameter value if it has run. The sequence of values is a pure function of the results: low first
// (when check_low), then midpoints lo + (hi − lo) / 2 until hi − lo ≤ resolution, then the verify_below
// values low + (lo − low)·k / (verify_below + 1), k = 1 … verify_below (none when low failed or lo = low).
struct BisectionState {
  bool done = false;
  double next_value = NAN;  // the trial to run next (when !done)
  double lo = NAN,
         hi = NAN;  // the bracket: lo passed (or is the assumed low), hi failed (or is the bound high)
  bool low_failed = false;    // the low value itself failed: nothing passes in [low, high]
  bool failure_seen = false;  // some trial failed (else hi is only the search bound, never tried)
  bool monotonic = true;      // no verification value below lo failed
  int trials = 0;             // trials consumed so far
};
BisectionState PlanBisection(const Bisection& b, const std::function<std::optional<bool>(double)>& known);
// Trials a complete search takes (each step halves the bracket, so the count does not depend on the results;
// fewer only when low fails), verification values included.
int BisectionTrialCount(const Bisection& b);

// FNV-1a 64 of a text, as 16 hex digits.
std::string Fnv1aHex(const std::string& text, uint64_t seed = 0xcbf29ce484222325ULL);

}  // namespace locomanip::tools::bench
