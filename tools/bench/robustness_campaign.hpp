// The run side of `locomanip bench robustness`: the tasks (suite × controller, at most one trial running
// each: a bisection's next value depends on its last result), the next trial of a task from the results so
// far, and the JobSource that runs the trials through the shared job loop (campaign_jobs.hpp), appending one
// line per trial to OUT/trials.jsonl (or OUT/errors.jsonl when a run is no result). robustness_main.cpp
// parses the options into a RobustnessCampaign; judging and reporting are in robustness_results.hpp.
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "tools/bench/campaign_jobs.hpp"
#include "tools/bench/robustness_results.hpp"

namespace locomanip::tools::bench {

// A search or a plain suite with one controller.
struct Task {
  std::size_t suite = 0;  // into RobustnessCampaign::suites
  std::string controller;
  bool running = false, done = false, errored = false;
  std::string error;  // errored: why its last trial is no result (--resume runs it again)
};

struct RobustnessCampaign {
  std::vector<Suite> suites;             // fingerprints include the condition (world, variables)
  std::vector<std::string> controllers;  // report order
  std::vector<Task> tasks;
  std::string out_abs;
  std::string locomanip_path, config_path, world_file;
  std::vector<std::string> variables;  // NAME=VALUE for every trial (the preset's included)
  std::string stack_prefix;            // stack names <prefix><n>
  double trial_timeout_s = 0;          // 0: 60 × the suite's duration + 300 s

  std::string trials_path() const { return out_abs + "/trials.jsonl"; }
  std::string errors_path() const { return out_abs + "/errors.jsonl"; }
  double TimeoutOf(const Suite& s) const {
    return trial_timeout_s > 0 ? trial_timeout_s : 60 * s.duration_s + 300;
  }
};

// "%.10g": parameter values in folder names, scenario comments and progress lines.
std::string FormatValue(double v);

// The next trial of a task given every result so far: nullopt when the task is complete.
struct NextTrial {
  std::string id;      // "run", "b00", "b01", ...
  double value = NAN;  // bisections: the parameter value
};
std::optional<NextTrial> NextTrialOf(const Suite& s, const std::string& controller,
                                     const std::vector<Trial>& all);

// The tasks of `campaign` as jobs; `results` (trials.jsonl so far) grows as trials end.
class RobustnessJobs : public JobSource {
 public:
  RobustnessJobs(RobustnessCampaign& campaign, std::vector<Trial>& results, std::string prog);
  std::optional<std::size_t> Peek() override;
  std::optional<JobLaunch> Prepare(std::size_t task, int domain, std::string* error) override;
  JobVerdict Finish(const FinishedJob& job) override;

 private:
  struct Pending {  // the trial a running task runs
    std::string trial_id, run_dir_rel;
    double value = NAN;
  };
  RobustnessCampaign& campaign_;
  std::vector<Trial>& results_;
  std::string prog_;
  std::vector<Pending> pending_;  // per task
  std::size_t launches_ = 0;
};

}  // namespace locomanip::tools::bench
