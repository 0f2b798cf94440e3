#include "tools/bench/robustness_campaign.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>

#include "tools/bench/campaign_records.hpp"

namespace locomanip::tools::bench {

std::string FormatValue(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}

std::optional<NextTrial> NextTrialOf(const Suite& s, const std::string& controller,
                                     const std::vector<Trial>& all) {
  const std::vector<Trial> mine = TrialsOf(all, s, controller);
  if (!s.bisect) {
    for (const auto& t : mine)
      if (!t.bisect) return std::nullopt;
    return NextTrial{"run", NAN};
  }
  const BisectionState st = PlanBisection(*s.bisect, [&](double v) -> std::optional<bool> {
    const Trial* t = FindBisectTrial(mine, v);
    return t ? std::optional<bool>(t->pass) : std::nullopt;
  });
  if (st.done) return std::nullopt;
  char id[16];
  std::snprintf(id, sizeof(id), "b%02d", st.trials);
  return NextTrial{id, st.next_value};
}

RobustnessJobs::RobustnessJobs(RobustnessCampaign& campaign, std::vector<Trial>& results, std::string prog)
    : campaign_(campaign), results_(results), prog_(std::move(prog)), pending_(campaign.tasks.size()) {}

std::optional<std::size_t> RobustnessJobs::Peek() {
  for (std::size_t i = 0; i < campaign_.tasks.size(); ++i) {
    Task& task = campaign_.tasks[i];
    if (task.running || task.done) continue;
    if (NextTrialOf(campaign_.suites[task.suite], task.controller, results_)) return i;
    task.done = true;
  }
  return std::nullopt;
}

std::optional<JobLaunch> RobustnessJobs::Prepare(std::size_t ti, int domain, std::string* error) {
  Task& task = campaign_.tasks[ti];
  const Suite& s = campaign_.suites[task.suite];
  const NextTrial next = *NextTrialOf(s, task.controller, results_);
  Pending& p = pending_[ti];
  p.trial_id = next.id;
  p.value = next.value;
  p.run_dir_rel = s.name + "/" + task.controller + "/" + next.id +
                  (std::isfinite(next.value) ? "_v" + FormatValue(next.value) : "");
  JobLaunch launch;
  launch.run_dir_abs = campaign_.out_abs + "/" + p.run_dir_rel;
  ResetDirectory(launch.run_dir_abs);  // before the trial's scenario file is written there
  std::string scenario = s.scenario;
  if (s.bisect) {
    // The trial's scenario: the suite's with the parameter set (the simulator validates it like any other).
    scenario = launch.run_dir_abs + "/scenario.yaml";
    try {
      std::ofstream(scenario) << "# " << s.scenario << " with " << s.bisect->parameter << " = "
                              << FormatValue(p.value) << " (locomanip bench robustness, suite " << s.name
                              << ")\n"
                              << ScenarioWithParameter(ReadFile(s.scenario), s.bisect->path, p.value);
    } catch (const std::exception& e) {
      *error = prog_ + ": " + s.name + ": cannot write the trial scenario: " + e.what();
      task.done = task.errored = true;
      return std::nullopt;
    }
  }
  launch.stack = campaign_.stack_prefix + std::to_string(launches_++);
  std::ostringstream d;
  d.precision(12);
  d << s.duration_s;
  launch.argv = {campaign_.locomanip_path,
                 "run",
                 "--config",
                 campaign_.config_path,
                 "--scenario",
                 scenario,
                 "--var",
                 "teleop=" + s.teleop,
                 "--var",
                 "gait=" + s.gait,
                 "--duration",
                 d.str(),
                 "--controller",
                 task.controller,
                 "--out",
                 launch.run_dir_abs,
                 "--stack",
                 launch.stack,
                 "--var",
                 "dds_domain=" + std::to_string(domain),
                 "--world",
                 campaign_.world_file};
  for (const auto& v : campaign_.variables) launch.argv.insert(launch.argv.end(), {"--var", v});
  launch.timeout_s = campaign_.TimeoutOf(s);
  task.running = true;
  return launch;
}

JobVerdict RobustnessJobs::Finish(const FinishedJob& job) {
  Task& task = campaign_.tasks[job.key];
  const Suite& s = campaign_.suites[task.suite];
  const Pending& p = pending_[job.key];
  task.running = false;
  std::string error = StoppedJobError(job, "trial");
  std::optional<Trial> t;
  if (error.empty()) {
    // The criteria see one flat object: the simulator's keys (sim_summary.json) and `locomanip run`'s own
    // top-level keys (summary.json; read leniently and separately, because its merged copy of the
    // simulator's keys currently lands inside its unclosed "processes" object).
    std::string perr;
    const auto run = ParseJsonObject(ReadFile(job.run_dir_abs + "/summary.json"), &perr, /*lenient=*/true);
    const auto sim = ParseJsonObject(ReadFile(job.run_dir_abs + "/sim_summary.json"), &perr);
    record::Json merged = sim ? *sim : record::Json{};
    if (run)
      for (auto m = run->begin(); m != run->end(); ++m) merged[m.key()] = *m;
    t = JudgeTrial(s, task.controller, p.trial_id, p.value, merged, &error);
    if (!t && !run) error = "no summary.json (locomanip run exited " + std::to_string(job.exit_code) + ")";
  }
  std::string head = s.name + " " + task.controller + " " + p.trial_id;
  if (std::isfinite(p.value))
    head += " (" + s.bisect->parameter + " = " + FormatValue(p.value) + ", " + s.bisect->report_name + " " +
            FormatValue(p.value * s.bisect->report_scale) + ")";
  JobVerdict v;
  if (!t) {
    if (error != "interrupted") {
      AppendLine(campaign_.errors_path(), ErrorRecordJson(
                                              [&](JsonWriter& w) {
                                                w.Field("suite", s.name);
                                                w.Field("controller", task.controller);
                                                w.Field("trial", p.trial_id);
                                                w.Field("value", p.value);
                                              },
                                              error, job.exit_code, p.run_dir_rel, job.wall_s));
      // The task stops here in this invocation (its next trial depends on this one); --resume retries it.
      task.done = task.errored = true;
      task.error = error;
    }
    v.event = head + ": ERROR (not a result; --resume runs it again): " + error + " (see " + job.run_dir_abs +
              "/run.log, stack.log)";
    return v;
  }
  t->run_dir = p.run_dir_rel;
  if (!std::isfinite(t->wall_time_s)) t->wall_time_s = job.wall_s;
  if (!AppendLine(campaign_.trials_path(), TrialToJson(*t)))
    v.stop = prog_ + ": cannot append to " + campaign_.trials_path();
  results_.push_back(*t);
  v.outcome = t->pass ? JobOutcome::kGood : JobOutcome::kBad;
  v.event = head + ": " + (t->pass ? "pass" : "FAIL: " + t->failures) + " (" + Duration(job.wall_s) + ")";
  return v;
}

}  // namespace locomanip::tools::bench
