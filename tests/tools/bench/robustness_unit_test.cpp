// Claims about the process-free parts of `locomanip bench robustness` (tools/bench/robustness_suite.hpp,
// robustness_results.hpp):
//   - every shipped suite (config/robustness/*.yaml) loads; a broken suite is refused with the file, the
//   line, the
//     key path, the value and what was expected (missing key, unknown key, missing scenario file, a parameter
//     path the scenario does not have, low >= high, a criterion with no or two conditions, an unknown
//     ${variable});
//   - parameter paths parse, and the modified scenario copy is a valid scenario with exactly that value
//   changed;
//   - criteria compare booleans, numbers and strings by kind, ranges inclusively, and a missing key fails;
//   - the bisection's sequence of values is a pure function of the results: it brackets a threshold to the
//     resolution in BisectionTrialCount trials, stops at once when low fails, and says when nothing failed;
//   - a run that is not a valid trial (set-up error, wall-clock fault, a supervisor restart, cut short) is an
//     error, not a result;
//   a trial
//     line round-trips; the summary and the report carry the bracket and the first failure.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>

#include "config/loader/config_node.hpp"
#include "tools/bench/robustness_results.hpp"
#include "tools/sim/scenario.hpp"

namespace locomanip::tools::bench {
namespace {

namespace fs = std::filesystem;

std::string Source() {
  return std::getenv("LOCOMANIP_SOURCE_DIR");
}
std::string ConfigDir() {
  return Source() + "/config";
}

class SuiteFile {
 public:
  SuiteFile(const std::string& tag, const std::string& text)
      : path_(std::string(std::getenv("LOCOMANIP_TEST_DIR")) + "/" + tag + "." + std::to_string(::getpid()) +
              ".yaml") {
    std::ofstream(path_) << text;
  }
  ~SuiteFile() { fs::remove(path_); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

const char* kGood =
    "name: probe\n"
    "description: a probe\n"
    "scenario: ${config_dir}/scenarios/push_trunk.yaml\n"
    "teleop: ${config_dir}/teleop/stand.yaml\n"
    "duration_s: 10\n"
    "pass:\n"
    "  - {key: fell, equals: false}\n"
    "bisect:\n"
    "  parameter: pushes[0].force_n[1]\n"
    "  report_as: {name: impulse_Ns, scale: 0.1}\n"
    "  low: 0\n"
    "  high: 400\n"
    "  resolution: 2\n";

// The ConfigError text of loading `text` (empty if it loads).
std::string LoadError(const std::string& text) {
  SuiteFile f("rsuite", text);
  try {
    LoadSuite(f.path(), ConfigDir());
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(RobustnessSuite, EveryShippedSuiteLoads) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(ConfigDir() + "/robustness")) {
    if (e.path().extension() != ".yaml") continue;
    ++n;
    try {
      const Suite s = LoadSuite(e.path().string(), ConfigDir());
      EXPECT_EQ(s.name, e.path().stem().string()) << "a suite is named like its file";
      EXPECT_FALSE(s.pass.empty());
      EXPECT_TRUE(fs::exists(s.scenario) && fs::exists(s.teleop));
      EXPECT_EQ(s.fingerprint.size(), 16u);
    } catch (const config::ConfigError& err) {
      ADD_FAILURE() << err.what();
    }
  }
  EXPECT_GE(n, 6)
      << "unknown_payload_blocks, push_trunk, push_end_effector, cart_push, cart_pull, payload_sweep";
}

TEST(RobustnessSuite, LoadsTheDocumentedFormat) {
  SuiteFile f("rsuite_ok", kGood);
  const Suite s = LoadSuite(f.path(), ConfigDir());
  EXPECT_EQ(s.name, "probe");
  EXPECT_EQ(s.scenario, fs::canonical(ConfigDir() + "/scenarios/push_trunk.yaml").string());
  EXPECT_EQ(s.gait, "trot");
  EXPECT_EQ(s.controllers, std::vector<std::string>{"decomposition"});
  ASSERT_TRUE(s.bisect.has_value());
  EXPECT_EQ(s.bisect->report_name, "impulse_Ns");
  EXPECT_EQ(s.bisect->report_scale, 0.1);
  EXPECT_TRUE(s.bisect->check_low);
  ASSERT_EQ(s.pass.size(), 1u);
  EXPECT_EQ(s.pass[0].Describe(), "fell == false");
}

TEST(RobustnessSuite, ErrorsNameTheFileTheKeyPathTheValueAndTheExpectation) {
  struct Case {
    std::string text, expect1, expect2;
  };
  const std::vector<Case> cases = {
      {Replace(kGood, "duration_s: 10\n", ""), "duration_s", "missing"},
      {Replace(kGood, "duration_s: 10\n", "duration_s: 10\nspeed: 3\n"), "speed", "unknown"},
      {Replace(kGood, "push_trunk.yaml", "no_such.yaml"), "scenario", "no_such.yaml does not exist"},
      {Replace(kGood, "pushes[0].force_n[1]", "pushes[3].force_n[1]"), "bisect.parameter", "no element 3"},
      {Replace(kGood, "pushes[0].force_n[1]", "pushes[0].force"), "bisect.parameter", "no key 'force'"},
      {Replace(kGood, "pushes[0].force_n[1]", "pushes[0].point"), "bisect.parameter", "not a number"},
      {Replace(kGood, "pushes[0].force_n[1]", "pushes[x]"), "bisect.parameter", "not a non-negative integer"},
      {Replace(kGood, "high: 400", "high: 0"), "bisect.high", "high > low"},
      {Replace(kGood, "resolution: 2", "resolution: 0"), "bisect.resolution", "resolution"},
      {Replace(kGood, "{key: fell, equals: false}", "{key: fell}"), "pass[0]", "equals, min or max"},
      {Replace(kGood, "{key: fell, equals: false}", "{key: fell, equals: false, min: 1}"), "pass[0]",
       "either equals or a range"},
      {Replace(kGood, "{key: fell, equals: false}", "{key: d, min: 2, max: 1}"), "pass[0].max", "max >= min"},
      {Replace(kGood, "pass:\n  - {key: fell, equals: false}\n", "pass: []\n"), "pass",
       "at least one criterion"},
      {Replace(kGood, "duration_s: 10\n", "duration_s: 10\ngait: gallop\n"), "gait", "gallop"},
      {Replace(kGood, "name: probe", "name: a probe"), "name", "letters, digits"},
      {Replace(kGood, "${config_dir}/teleop", "${home}/teleop"), "teleop", "unknown variable ${home}"},
  };
  for (const auto& c : cases) {
    const std::string error = LoadError(c.text);
    ASSERT_FALSE(error.empty()) << "accepted:\n" << c.text;
    EXPECT_NE(error.find(".yaml"), std::string::npos) << "names the file: " << error;
    EXPECT_NE(error.find(c.expect1), std::string::npos) << error;
    EXPECT_NE(error.find(c.expect2), std::string::npos) << error;
  }
  // A line number where the offending key is.
  const std::string error = LoadError(Replace(kGood, "high: 400", "high: fast"));
  EXPECT_NE(error.find(":12:"), std::string::npos) << error;
  EXPECT_NE(error.find("\"fast\""), std::string::npos) << error;
}

TEST(RobustnessSuite, ParameterPathsAndTheModifiedScenarioCopy) {
  const auto path = ParseParameterPath("pushes[0].force_n[1]");
  ASSERT_EQ(path.size(), 4u);
  EXPECT_EQ(std::get<std::string>(path[0]), "pushes");
  EXPECT_EQ(std::get<std::size_t>(path[1]), 0u);
  EXPECT_EQ(std::get<std::string>(path[2]), "force_n");
  EXPECT_EQ(std::get<std::size_t>(path[3]), 1u);
  EXPECT_EQ(ParseParameterPath("payload.mass_kg").size(), 2u);
  for (const char* bad : {"", "[0]", "a..b", "a[", "a[]", "a b", ".a"})
    EXPECT_THROW(ParseParameterPath(bad), std::invalid_argument) << bad;

  std::ifstream in(ConfigDir() + "/scenarios/push_trunk.yaml");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(ParameterValue(text, path), 100.0);
  const std::string copy = ScenarioWithParameter(text, path, 237.5);
  EXPECT_EQ(ParameterValue(copy, path), 237.5);
  // The copy is a valid scenario for the simulator, equal to the original but for the one number.
  const sim::Scenario original = sim::ParseScenario(text, "push_trunk.yaml");
  const sim::Scenario changed = sim::ParseScenario(copy, "copy.yaml");
  ASSERT_EQ(changed.pushes.size(), 1u);
  EXPECT_EQ(changed.pushes[0].force_n[1], 237.5);
  EXPECT_EQ(changed.pushes[0].force_n[0], original.pushes[0].force_n[0]);
  EXPECT_EQ(changed.pushes[0].start_s, original.pushes[0].start_s);
  EXPECT_EQ(changed.pushes[0].duration_s, original.pushes[0].duration_s);
  EXPECT_EQ(changed.name, original.name);
  EXPECT_THROW(ScenarioWithParameter(text, ParseParameterPath("pushes[0].point"), 1), std::invalid_argument);
}

record::Json Scalar(const std::string& json_value) {
  const auto j = ParseJsonObject("{\"k\": " + json_value + "}", nullptr);
  return j->at("k");
}

TEST(RobustnessSuite, CriteriaCompareByKindAndRangesAreInclusive) {
  record::Json summary = {{"fell", Scalar("false")},
                          {"distance_m", Scalar("10.0")},
                          {"scenario", Scalar("\"x\"")},
                          {"fall_time_s", Scalar("null")}};
  Criterion fell{"fell", Scalar("false"), "false", {}, {}};
  EXPECT_TRUE(CheckCriterion(fell, summary).pass);
  summary["fell"] = Scalar("true");
  const auto r = CheckCriterion(fell, summary);
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(r.value, "true");
  EXPECT_EQ(r.reason, "fell = true, expected false");

  Criterion dist{"distance_m", {}, {}, 10.0, {}};
  EXPECT_TRUE(CheckCriterion(dist, summary).pass) << "min is inclusive";
  summary["distance_m"] = Scalar("9.5");
  EXPECT_EQ(CheckCriterion(dist, summary).reason, "distance_m = 9.5 < min 10");
  Criterion upper{"distance_m", {}, {}, {}, 5.0};
  EXPECT_FALSE(CheckCriterion(Criterion{"distance_m", {}, {}, {}, 5.0}, summary).pass);
  EXPECT_EQ(CheckCriterion(upper, summary).reason, "distance_m = 9.5 > max 5");
  EXPECT_FALSE(CheckCriterion(Criterion{"fall_time_s", {}, {}, 0.0, {}}, summary).pass)
      << "null is not a number";
  const auto missing = CheckCriterion(Criterion{"box_on_table", {}, {}, 1.0, {}}, summary);
  EXPECT_FALSE(missing.pass);
  EXPECT_EQ(missing.value, "missing");
  Criterion name{"scenario", Scalar("\"x\""), "x", {}, {}};
  EXPECT_TRUE(CheckCriterion(name, summary).pass);
  Criterion number_vs_bool{"fell", Scalar("1"), "1", {}, {}};
  EXPECT_FALSE(CheckCriterion(number_vs_bool, summary).pass) << "true is not the number 1";
}

// A search against a robot whose trial at value v passes when passes(v).
std::vector<double> SearchWith(const Bisection& b, const std::function<bool(double)>& passes,
                               BisectionState* final_state) {
  std::map<double, bool> results;
  std::vector<double> order;
  for (int guard = 0; guard < 100; ++guard) {
    const BisectionState st = PlanBisection(b, [&](double v) -> std::optional<bool> {
      const auto it = results.find(v);
      return it == results.end() ? std::nullopt : std::optional<bool>(it->second);
    });
    if (st.done) {
      *final_state = st;
      return order;
    }
    order.push_back(st.next_value);
    results[st.next_value] = passes(st.next_value);
  }
  ADD_FAILURE() << "the search did not end";
  return order;
}

// A search against a threshold: values up to `threshold` pass.
std::vector<double> Search(const Bisection& b, double threshold, BisectionState* final_state) {
  return SearchWith(
      b, [threshold](double v) { return v <= threshold; }, final_state);
}

TEST(RobustnessBisection, BracketsTheThresholdToTheResolutionDeterministically) {
  Bisection b;
  b.low = 0;
  b.high = 400;
  b.resolution = 2;
  BisectionState st;
  const std::vector<double> order = Search(b, 123.4, &st);
  EXPECT_EQ(static_cast<int>(order.size()), BisectionTrialCount(b));
  EXPECT_EQ(BisectionTrialCount(b),
            1 + 8 + 3);  // 400 / 2^8 = 1.56 <= 2, then 3 values below the largest pass
  EXPECT_EQ(order[0], 0.0) << "low is checked first";
  EXPECT_EQ(order[1], 200.0);
  EXPECT_EQ(order[2], 100.0);
  EXPECT_LE(st.lo, 123.4);
  EXPECT_GT(st.hi, 123.4);
  EXPECT_LE(st.hi - st.lo, 2.0);
  EXPECT_TRUE(st.failure_seen);
  EXPECT_FALSE(st.low_failed);
  BisectionState again;
  EXPECT_EQ(Search(b, 123.4, &again), order) << "same results, same values";

  BisectionState none;
  EXPECT_EQ(Search(b, -1, &none).size(), 1u) << "low fails: the search stops";
  EXPECT_TRUE(none.low_failed);
  BisectionState all;
  Search(b, 1e9, &all);
  EXPECT_FALSE(all.failure_seen) << "nothing failed: the upper bound was never crossed";
  EXPECT_GE(all.lo, 398.0);
  b.check_low = false;
  BisectionState nolow;
  EXPECT_EQ(Search(b, 123.4, &nolow).front(), 200.0);
}

TEST(RobustnessBisection, ValuesBelowTheLargestPassAreTriedAndAFailureThereIsNotMonotonic) {
  Bisection b;
  b.low = 0;
  b.high = 1600;
  b.resolution = 12.5;  // push_end_effector.yaml's, in N of a 0.1 s push
  // The end-effector push of session 18: 10 N·s (100 N) survived, 5 and 7.5 N·s fell, 2.5 survived.
  const auto ee_push = [](double v) { return v <= 30 || (v >= 90 && v <= 100); };
  BisectionState st;
  const std::vector<double> order = SearchWith(b, ee_push, &st);
  ASSERT_GE(order.size(), 3u);
  EXPECT_EQ(static_cast<int>(order.size()), BisectionTrialCount(b));
  const double lo = st.lo;
  EXPECT_EQ(lo, 100.0) << "0, 800, 400, 200, 100 pass, 150, 125, 112.5: the session-17 search";
  EXPECT_EQ(order[order.size() - 3], lo / 4) << "then low + (lo − low)·k / 4, k = 1, 2, 3";
  EXPECT_EQ(order[order.size() - 2], lo / 2);
  EXPECT_EQ(order[order.size() - 1], 3 * lo / 4);
  EXPECT_FALSE(st.monotonic);
  BisectionState plain;
  Search(b, 100, &plain);
  EXPECT_TRUE(plain.monotonic);
  b.verify_below = 0;
  BisectionState unchecked;
  EXPECT_EQ(SearchWith(b, ee_push, &unchecked).size(), static_cast<std::size_t>(BisectionTrialCount(b)));
  EXPECT_TRUE(unchecked.monotonic) << "nothing below was tried: the old, blind search";
}

record::Json Summary(const std::string& extra = "") {
  return *ParseJsonObject(
      "{\"fell\": false, \"faulted\": false, \"fault_reason\": \"\", \"setup_error\": \"\", "
      "\"aborted\": false, \"distance_m\": 0.25, \"sim_time_s\": 10.001, \"ran_s\": 10, "
      "\"wall_time_s\": 20.5, \"final_state_hash\": \"abc\"" +
          extra + "}",
      nullptr);
}

Suite PushSuite() {
  SuiteFile f("rsuite_push", kGood);
  return LoadSuite(f.path(), ConfigDir());
}

TEST(RobustnessResults, InvalidRunsAreErrorsAndTrialsJudgeEveryCriterion) {
  const Suite s = PushSuite();
  std::string error;
  auto t = JudgeTrial(s, "decomposition", "b03", 150, Summary(), &error);
  ASSERT_TRUE(t) << error;
  EXPECT_TRUE(t->pass);
  EXPECT_EQ(t->reported_value, 15.0);
  EXPECT_EQ(t->fingerprint, s.fingerprint);

  record::Json fell = Summary();
  fell["fell"] = Scalar("true");
  t = JudgeTrial(s, "decomposition", "b04", 300, fell, &error);
  ASSERT_TRUE(t) << error;
  EXPECT_FALSE(t->pass);
  EXPECT_EQ(t->failed_key, "fell");
  EXPECT_EQ(t->failed_reason, "fell = true, expected false");

  record::Json setup = Summary();
  setup["setup_error"] = Scalar("\"the stack did not leave STARTING\"");
  EXPECT_FALSE(JudgeTrial(s, "decomposition", "b00", 0, setup, &error));
  EXPECT_NE(error.find("did not leave STARTING"), std::string::npos);
  record::Json wall = Summary();
  wall["faulted"] = Scalar("true");
  wall["fault_reason"] = Scalar("\"sim is hung: heartbeat stopped for 3911.7 ms\"");
  EXPECT_FALSE(JudgeTrial(s, "decomposition", "b00", 0, wall, &error));
  EXPECT_NE(error.find("wall-clock fault"), std::string::npos);
  std::string perr;
  record::Json restarted = Summary();
  restarted["processes"] = (*ParseJsonObject(
      R"({"p": {"sim": {"restarts": 0}, "nmpc": {"restarts": 2, "state": "running"}}})", &perr))["p"];
  EXPECT_FALSE(JudgeTrial(s, "decomposition", "b00", 0, restarted, &error));
  EXPECT_NE(error.find("restarted by the supervisor, not a controller result"), std::string::npos) << error;
  EXPECT_NE(error.find("nmpc 2x"), std::string::npos) << error;
  record::Json cut = Summary();
  cut["ran_s"] = Scalar("4.5");
  EXPECT_FALSE(JudgeTrial(s, "decomposition", "b00", 0, cut, &error));
  EXPECT_NE(error.find("stopped at t = 4.50 s"), std::string::npos);
  EXPECT_FALSE(
      JudgeTrial(s, "decomposition", "b00", 0, *ParseJsonObject("{\"setup_error\": \"\"}", nullptr), &error));
  EXPECT_NE(error.find("no simulator keys"), std::string::npos);
}

TEST(RobustnessResults, ANonMonotonicCellQuotesTheLargestValueBelowWhichEveryTrialPassed) {
  const Suite s = PushSuite();
  std::vector<Trial> trials;
  const auto passes = [](double v) { return v <= 40 || (v >= 100 && v <= 123); };
  for (int k = 0; k < 30; ++k) {
    const BisectionState st = PlanBisection(*s.bisect, [&](double v) -> std::optional<bool> {
      const Trial* t = FindBisectTrial(trials, v);
      return t ? std::optional<bool>(t->pass) : std::nullopt;
    });
    if (st.done) break;
    record::Json sum = Summary();
    if (!passes(st.next_value)) sum["fell"] = Scalar("true");
    std::string error;
    auto t = JudgeTrial(s, "decomposition", "b" + std::to_string(k), st.next_value, sum, &error);
    ASSERT_TRUE(t) << error;
    trials.push_back(*t);
  }
  const CellResult c = Summarize(s, "decomposition", trials);
  ASSERT_TRUE(c.complete);
  EXPECT_FALSE(c.state.monotonic);
  EXPECT_GT(c.largest_pass, 100.0);
  EXPECT_LT(c.smallest_fail, 100.0) << "a verification value below the largest pass fell";
  EXPECT_LE(c.all_pass_up_to, 40.0);
  EXPECT_GT(c.all_pass_up_to, 0.0);
  EXPECT_NEAR(c.all_pass_up_to_reported, 0.1 * c.all_pass_up_to, 1e-12);
  const std::string md = RobustnessReportMarkdown({s}, {"decomposition"}, trials, "note");
  EXPECT_NE(md.find("not monotonic"), std::string::npos) << md;
  const auto top = ParseJsonObject(RobustnessSummaryJson({s}, {"decomposition"}, trials, {}), nullptr);
  ASSERT_TRUE(top);
  const record::Json& cell = (*top)["suites"][0]["controllers"][0];
  EXPECT_EQ(cell["monotonic"], false) << cell.dump();
  EXPECT_NEAR(cell["all_pass_up_to_value"].get<double>(), c.all_pass_up_to, 1e-12);
}

TEST(RobustnessResults, TrialLinesRoundTripAndTheSummaryHasTheBracket) {
  const Suite s = PushSuite();
  // The search against a robot that survives up to 123 N (12.3 N s): its trials, as lines, read back.
  std::vector<Trial> trials;
  for (int k = 0; k < 20; ++k) {
    const BisectionState st = PlanBisection(*s.bisect, [&](double v) -> std::optional<bool> {
      const Trial* t = FindBisectTrial(trials, v);
      return t ? std::optional<bool>(t->pass) : std::nullopt;
    });
    if (st.done) break;
    record::Json sum = Summary();
    if (st.next_value > 123) sum["fell"] = Scalar("true");
    std::string error;
    auto t = JudgeTrial(s, "decomposition", "b0" + std::to_string(k), st.next_value, sum, &error);
    ASSERT_TRUE(t) << error;
    t->run_dir = "probe/decomposition/b0" + std::to_string(k);
    auto back = TrialFromJson(TrialToJson(*t), &error);
    ASSERT_TRUE(back) << error << "\n" << TrialToJson(*t);
    EXPECT_EQ(back->value, t->value) << "every digit";
    EXPECT_EQ(back->pass, t->pass);
    EXPECT_EQ(back->failed_reason, t->failed_reason);
    EXPECT_EQ(back->run_dir, t->run_dir);
    trials.push_back(*back);
  }
  const CellResult c = Summarize(s, "decomposition", trials);
  EXPECT_TRUE(c.complete);
  EXPECT_EQ(c.trials, BisectionTrialCount(*s.bisect));
  EXPECT_LE(c.largest_pass, 123.0);
  EXPECT_GT(c.smallest_fail, 123.0);
  EXPECT_LE(c.smallest_fail - c.largest_pass, 2.0);
  EXPECT_NEAR(c.largest_pass_reported, 0.1 * c.largest_pass, 1e-12);
  EXPECT_EQ(c.smallest_fail_reason, "fell = true, expected false");
  // Another fingerprint (the suite's files changed) is not this suite's result.
  Suite changed = s;
  changed.fingerprint = "0000000000000000";
  EXPECT_EQ(Summarize(changed, "decomposition", trials).trials, 0);

  const std::string json = RobustnessSummaryJson({s}, {"decomposition"}, trials, {{"git_revision", "\"x\""}});
  const auto top = ParseJsonObject(json, nullptr);
  ASSERT_TRUE(top) << json;
  EXPECT_EQ(Text(*top, "bench"), "robustness");
  EXPECT_TRUE(Bool(*top, "complete"));
  EXPECT_EQ(Text(*top, "git_revision"), "x");
  EXPECT_NE(json.find("\"largest_pass_impulse_Ns\":"), std::string::npos) << json;
  EXPECT_NE(json.find("\"bracket\":["), std::string::npos) << json;
  const std::string md = RobustnessReportMarkdown({s}, {"decomposition"}, trials, "note");
  EXPECT_NE(md.find("| `probe` | largest impulse_Ns"), std::string::npos) << md;
  EXPECT_NE(md.find("fell = true, expected false"), std::string::npos) << md;
}

TEST(RobustnessResults, ControllerSelection) {
  Suite s;
  s.controllers = {"decomposition", "kinocentroidal"};
  EXPECT_EQ(SelectControllers(s, ""), s.controllers);
  EXPECT_EQ(SelectControllers(s, "both"), s.controllers);
  EXPECT_EQ(SelectControllers(s, "kinocentroidal"), std::vector<std::string>{"kinocentroidal"});
  EXPECT_TRUE(SelectControllers(s, "stand").empty());
}

}  // namespace
}  // namespace locomanip::tools::bench
