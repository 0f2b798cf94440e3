#include "tools/bench/robustness_results.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "tools/common/json_writer.hpp"

namespace locomanip::tools::bench {
namespace {

std::string G(double v, const char* fmt = "%.6g") {
  if (!std::isfinite(v)) return "–";
  char buf[48];
  std::snprintf(buf, sizeof(buf), fmt, v);
  return buf;
}

void Maybe(JsonWriter& w, const std::string& key, double v) {
  w.Key(key);
  w.Value(v);  // NaN → null
}

}  // namespace

std::optional<Trial> JudgeTrial(const Suite& suite, const std::string& controller,
                                const std::string& trial_id, double value, const record::Json& summary,
                                std::string* error) {
  auto fail = [&](const std::string& what) -> std::optional<Trial> {
    if (error) *error = what;
    return std::nullopt;
  };
  if (summary.empty()) return fail("no summary.json");
  if (const std::string why = RunSetupError(summary); !why.empty()) return fail(why);
  if (!summary.count("distance_m") || !summary.count("fell"))
    return fail(
        "the summary has no simulator keys (distance_m, fell): the simulator wrote no sim_summary.json");
  Trial t;
  t.suite = suite.name;
  t.controller = controller;
  t.trial = trial_id;
  t.fingerprint = suite.fingerprint;
  t.bisect = suite.bisect.has_value();
  if (suite.bisect) {
    t.parameter = suite.bisect->parameter;
    t.value = value;
    t.report_name = suite.bisect->report_name;
    t.reported_value = value * suite.bisect->report_scale;
  }
  t.fell = Bool(summary, "fell");
  t.faulted = Bool(summary, "faulted");
  t.fault_reason = Text(summary, "fault_reason");
  t.distance_m = Number(summary, "distance_m");
  t.sim_time_s = Number(summary, "sim_time_s");
  t.wall_time_s = Number(summary, "wall_time_s");
  t.final_state_hash = Text(summary, "final_state_hash");
  // Wall-clock faults and supervisor restarts on an overloaded machine: no result (terrain_bench.hpp).
  if (const std::string why = NotAControllerResult(t.faulted, t.fault_reason, summary); !why.empty())
    return fail(why);
  const double ran = Number(summary, "ran_s", t.sim_time_s);
  if (const std::string why = CutShortError(t.fell, t.faulted, ran, suite.duration_s); !why.empty())
    return fail(why);
  t.pass = true;
  for (const Criterion& c : suite.pass) {
    const CriterionResult r = CheckCriterion(c, summary);
    if (r.pass) continue;
    if (t.pass) {
      t.failed_key = c.key;
      t.failed_value = r.value;
      t.failed_reason = r.reason;
    }
    t.pass = false;
    t.failures += (t.failures.empty() ? "" : "; ") + r.reason;
  }
  return t;
}

std::string TrialToJson(const Trial& t) {
  JsonWriter w;
  w.BeginObject();
  w.Field("suite", t.suite);
  w.Field("controller", t.controller);
  w.Field("trial", t.trial);
  w.Field("fingerprint", t.fingerprint);
  w.Field("bisect", t.bisect);
  w.Field("parameter", t.parameter);
  // The value with every digit: a resumed search recomputes the same midpoints and must find this line.
  char exact[40];
  std::snprintf(exact, sizeof(exact), "%.17g", t.value);
  w.Key("value");
  if (std::isfinite(t.value))
    w.Value(std::string(exact));
  else
    w.Null();
  w.Field("report_name", t.report_name);
  Maybe(w, "reported_value", t.reported_value);
  w.Field("pass", t.pass);
  w.Field("failed_key", t.failed_key);
  w.Field("failed_value", t.failed_value);
  w.Field("failed_reason", t.failed_reason);
  w.Field("failures", t.failures);
  w.Field("fell", t.fell);
  w.Field("faulted", t.faulted);
  w.Field("fault_reason", t.fault_reason);
  Maybe(w, "distance_m", t.distance_m);
  Maybe(w, "sim_time_s", t.sim_time_s);
  Maybe(w, "wall_time_s", t.wall_time_s);
  w.Field("final_state_hash", t.final_state_hash);
  w.Field("run_dir", t.run_dir);
  w.EndObject();
  return w.str();
}

std::optional<Trial> TrialFromJson(const std::string& line, std::string* error) {
  const auto j = ParseJsonObject(line, error);
  if (!j) return std::nullopt;
  for (const char* key : {"suite", "controller", "trial", "fingerprint", "pass"})
    if (!j->count(key)) {
      if (error) *error = std::string("no \"") + key + "\"";
      return std::nullopt;
    }
  Trial t;
  t.suite = Text(*j, "suite");
  t.controller = Text(*j, "controller");
  t.trial = Text(*j, "trial");
  t.fingerprint = Text(*j, "fingerprint");
  t.bisect = Bool(*j, "bisect");
  t.parameter = Text(*j, "parameter");
  const std::string v = Text(*j, "value");
  t.value = v.empty() ? NAN : std::strtod(v.c_str(), nullptr);
  t.report_name = Text(*j, "report_name");
  t.reported_value = Number(*j, "reported_value");
  t.pass = Bool(*j, "pass");
  t.failed_key = Text(*j, "failed_key");
  t.failed_value = Text(*j, "failed_value");
  t.failed_reason = Text(*j, "failed_reason");
  t.failures = Text(*j, "failures");
  t.fell = Bool(*j, "fell");
  t.faulted = Bool(*j, "faulted");
  t.fault_reason = Text(*j, "fault_reason");
  t.distance_m = Number(*j, "distance_m");
  t.sim_time_s = Number(*j, "sim_time_s");
  t.wall_time_s = Number(*j, "wall_time_s");
  t.final_state_hash = Text(*j, "final_state_hash");
  t.run_dir = Text(*j, "run_dir");
  return t;
}

std::vector<Trial> ReadTrials(const std::string& path, std::vector<std::string>* warnings) {
  std::vector<Trial> out;
  std::ifstream in(path);
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::string error;
    auto t = TrialFromJson(line, &error);
    if (!t) {
      if (warnings) warnings->push_back(path + ":" + std::to_string(n) + ": skipped: " + error);
      continue;
    }
    out.push_back(std::move(*t));
  }
  return out;
}

std::vector<Trial> TrialsOf(const std::vector<Trial>& all, const Suite& suite,
                            const std::string& controller) {
  std::vector<Trial> out;
  for (const auto& t : all)
    if (t.suite == suite.name && t.controller == controller && t.fingerprint == suite.fingerprint)
      out.push_back(t);
  return out;
}

const Trial* FindBisectTrial(const std::vector<Trial>& trials, double value) {
  for (const auto& t : trials)
    if (t.bisect && std::fabs(t.value - value) <= 1e-9 * std::max(1.0, std::fabs(value))) return &t;
  return nullptr;
}

CellResult Summarize(const Suite& suite, const std::string& controller, const std::vector<Trial>& all) {
  CellResult c;
  c.suite = suite.name;
  c.controller = controller;
  const std::vector<Trial> mine = TrialsOf(all, suite, controller);
  if (!suite.bisect) {
    c.trials_planned = 1;
    for (const auto& t : mine)
      if (!t.bisect) {
        c.trials = 1;
        c.complete = true;
        c.pass = t.pass;
        c.failed_reason = t.failures;
        c.run_dir = t.run_dir;
        c.distance_m = t.distance_m;
        break;
      }
    return c;
  }
  c.bisect = true;
  const Bisection& b = *suite.bisect;
  c.trials_planned = BisectionTrialCount(b);
  c.state = PlanBisection(b, [&](double v) -> std::optional<bool> {
    const Trial* t = FindBisectTrial(mine, v);
    return t ? std::optional<bool>(t->pass) : std::nullopt;
  });
  c.trials = c.state.trials;
  c.complete = c.state.done;
  // lo is a measured pass only when some trial at lo passed (low itself with check_low, or a midpoint).
  if (const Trial* t = FindBisectTrial(mine, c.state.lo); t && t->pass)
    c.largest_pass = c.state.lo;
  else if (!b.check_low && !c.state.low_failed)
    c.largest_pass = c.state.lo;  // assumed, documented as such
  for (const auto& t : mine)
    if (!t.pass && (!std::isfinite(c.smallest_fail) || t.value < c.smallest_fail)) {
      c.smallest_fail = t.value;
      c.smallest_fail_reason = t.failures;
    }
  c.largest_pass_reported = c.largest_pass * b.report_scale;
  c.smallest_fail_reported = c.smallest_fail * b.report_scale;
  std::vector<const Trial*> tried;
  for (const auto& t : mine)
    if (t.bisect) tried.push_back(&t);
  std::sort(tried.begin(), tried.end(), [](const Trial* a, const Trial* b) { return a->value < b->value; });
  for (const Trial* t : tried) {
    if (!t->pass) break;
    c.all_pass_up_to = t->value;
  }
  if (!b.check_low && !c.state.low_failed && !std::isfinite(c.all_pass_up_to) &&
      std::isfinite(c.largest_pass))
    c.all_pass_up_to = b.low;  // the assumed low, as largest_pass
  c.all_pass_up_to_reported = c.all_pass_up_to * b.report_scale;
  return c;
}

std::vector<std::string> SelectControllers(const Suite& suite, const std::string& selection) {
  std::vector<std::string> wanted;
  if (selection.empty()) return suite.controllers;
  if (selection == "both")
    wanted = {"decomposition", "kinocentroidal"};
  else
    wanted = {selection};
  std::vector<std::string> out;
  for (const auto& c : suite.controllers)
    if (std::find(wanted.begin(), wanted.end(), c) != wanted.end()) out.push_back(c);
  return out;
}

std::string RobustnessSummaryJson(const std::vector<Suite>& suites,
                                  const std::vector<std::string>& controllers, const std::vector<Trial>& all,
                                  const std::vector<std::pair<std::string, std::string>>& extra) {
  JsonWriter w;
  w.BeginObject();
  w.Field("bench", "robustness");
  bool plain_ok = true, complete = true;
  w.Key("suites").BeginArray();
  for (const Suite& s : suites) {
    w.BeginObject();
    w.Field("name", s.name);
    w.Field("description", s.description);
    w.Field("file", s.file);
    w.Field("scenario", s.scenario);
    w.Field("teleop", s.teleop);
    w.Field("duration_s", s.duration_s);
    w.Field("gait", s.gait);
    w.Field("fingerprint", s.fingerprint);
    w.Field("kind", s.bisect ? "bisect" : "pass");
    w.Key("criteria").BeginArray();
    for (const auto& c : s.pass) w.Value(c.Describe());
    w.EndArray();
    if (s.bisect) {
      w.Key("bisect").BeginObject();
      w.Field("parameter", s.bisect->parameter);
      w.Field("report_name", s.bisect->report_name);
      w.Field("report_scale", s.bisect->report_scale);
      w.Field("low", s.bisect->low);
      w.Field("high", s.bisect->high);
      w.Field("resolution", s.bisect->resolution);
      w.Field("check_low", s.bisect->check_low);
      w.EndObject();
    }
    w.Key("controllers").BeginArray();
    for (const auto& name : controllers) {
      if (std::find(s.controllers.begin(), s.controllers.end(), name) == s.controllers.end()) continue;
      const CellResult c = Summarize(s, name, all);
      complete &= c.complete;
      w.BeginObject();
      w.Field("name", name);
      w.Field("trials", c.trials);
      w.Field("trials_planned", c.trials_planned);
      w.Field("complete", c.complete);
      if (!c.bisect) {
        plain_ok &= c.complete && c.pass;
        w.Key("pass");
        if (c.complete)
          w.Value(c.pass);
        else
          w.Null();
        w.Field("failed_reason", c.failed_reason);
        Maybe(w, "distance_m", c.distance_m);
        w.Field("run_dir", c.run_dir);
      } else {
        Maybe(w, "largest_pass_value", c.largest_pass);
        Maybe(w, "smallest_fail_value", c.smallest_fail);
        Maybe(w, "largest_pass_" + s.bisect->report_name, c.largest_pass_reported);
        Maybe(w, "smallest_fail_" + s.bisect->report_name, c.smallest_fail_reported);
        w.Field("smallest_fail_reason", c.smallest_fail_reason);
        w.Field("low_failed", c.state.low_failed);
        w.Field("upper_bound_reached", !c.state.failure_seen && c.complete);
        w.Key("bracket").BeginArray().Value(c.state.lo).Value(c.state.hi).EndArray();
        w.Field("monotonic", c.state.monotonic);
        Maybe(w, "all_pass_up_to_value", c.all_pass_up_to);
        Maybe(w, "all_pass_up_to_" + s.bisect->report_name, c.all_pass_up_to_reported);
      }
      w.EndObject();
    }
    w.EndArray();
    w.EndObject();
  }
  w.EndArray();
  w.Field("all_plain_suites_passed", plain_ok);
  w.Field("complete", complete);
  w.EndObject();
  record::Json doc = w.json();
  for (const auto& [key, raw] : extra) {  // JSON texts; one that is not JSON is kept as a string
    record::Json v;
    std::string error;
    doc[key] = record::ParseJson(raw, &v, &error) ? std::move(v) : record::Json(raw);
  }
  return record::DumpJson(doc);
}

std::string RobustnessReportMarkdown(const std::vector<Suite>& suites,
                                     const std::vector<std::string>& controllers,
                                     const std::vector<Trial>& all, const std::string& header_note) {
  std::string md = "# Robustness scenarios\n\n" + header_note + "\n\n| scenario | measure |";
  for (const auto& c : controllers) md += " " + c + " |";
  md += "\n|---|---|";
  for (std::size_t i = 0; i < controllers.size(); ++i) md += "---|";
  md += "\n";
  for (const Suite& s : suites) {
    md += "| `" + s.name + "` | ";
    md += s.bisect ? "largest " + s.bisect->report_name + " that passes (bisection on `" +
                         s.bisect->parameter + "`)"
                   : "pass";
    md += " |";
    for (const auto& name : controllers) {
      if (std::find(s.controllers.begin(), s.controllers.end(), name) == s.controllers.end()) {
        md += " not in the suite |";
        continue;
      }
      const CellResult c = Summarize(s, name, all);
      std::string cell;
      if (c.trials == 0) {
        cell = "not run";
      } else if (!c.bisect) {
        cell = c.pass ? "**PASS**" : "**FAIL**: " + c.failed_reason;
        if (std::isfinite(c.distance_m)) cell += " (distance " + G(c.distance_m, "%.2f") + " m)";
      } else if (c.state.low_failed) {
        cell = "**none**: fails at low = " + G(s.bisect->low) + " (" + c.smallest_fail_reason + ")";
      } else if (!c.state.monotonic) {
        cell = "**" + G(c.all_pass_up_to_reported, "%.4g") +
               "** (every value tried up to it passes; not "
               "monotonic: " +
               G(c.largest_pass_reported, "%.4g") + " passes, " + G(c.smallest_fail_reported, "%.4g") +
               " fails: " + c.smallest_fail_reason + ")";
      } else {
        cell = "**" + G(c.largest_pass_reported, "%.4g") + "**";
        if (std::isfinite(c.smallest_fail))
          cell += " (fails at " + G(c.smallest_fail_reported, "%.4g") + ": " + c.smallest_fail_reason + ")";
        else if (c.complete)
          cell += " (≥: nothing failed up to the bound " +
                  G(s.bisect->high * s.bisect->report_scale, "%.4g") + ")";
      }
      if (!c.complete)
        cell +=
            " — incomplete, " + std::to_string(c.trials) + "/" + std::to_string(c.trials_planned) + " trials";
      else if (c.bisect)
        cell += ", " + std::to_string(c.trials) + " trials";
      md += " " + cell + " |";
    }
    md += "\n";
  }
  md += "\n## Suites\n\n";
  for (const Suite& s : suites) {
    md += "- `" + s.name + "`: " + s.description + " Pass: ";
    for (std::size_t i = 0; i < s.pass.size(); ++i)
      md += (i ? ", " : "") + std::string("`") + s.pass[i].Describe() + "`";
    md += ". " + G(s.duration_s, "%.4g") + " s, gait " + s.gait + ".";
    if (s.bisect)
      md += " Bisection of `" + s.bisect->parameter + "` in [" + G(s.bisect->low) + ", " + G(s.bisect->high) +
            "] to " + G(s.bisect->resolution) + ", then " + std::to_string(s.bisect->verify_below) +
            " values below the largest pass; " + s.bisect->report_name + " = value × " +
            G(s.bisect->report_scale) + ".";
    md += "\n";
  }
  return md;
}

}  // namespace locomanip::tools::bench
