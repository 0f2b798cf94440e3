// The job loop both campaign programs run (locomanip-bench-terrain, locomanip-bench-robustness): up to N
// `locomanip run` children at once, each on a DDS domain of its own under the host-wide locks
// (tools/common/dds_domain_lock.hpp), each killed past its wall limit; a progress line with the ETA; on
// SIGINT/SIGTERM the running children are stopped and not recorded, so a second invocation resumes. What to
// run next and what a finished run means stay the program's: a JobSource. Set-up / orchestration code: none
// of it runs in a control loop.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tools/bench/campaign_process.hpp"

namespace locomanip::tools::bench {

// One run to launch, as its program prepared it (its folder emptied, its inputs written).
struct JobLaunch {
  std::vector<std::string> argv;
  std::string run_dir_abs;  // command.txt and run.log go here
  std::string stack;        // cleaned up before the launch and after the exit
  double timeout_s = 0;     // wall limit (ChildRun::Poll)
};

// A run that has ended, as the loop saw it.
struct FinishedJob {
  std::size_t key = 0;  // the program's key of the run (JobSource::Peek)
  int exit_code = -1;   // 128 + signal; -1 unknown
  double wall_s = 0;
  std::string run_dir_abs;
  double timeout_s = 0;
  bool timed_out = false;    // its wall limit killed it
  bool interrupted = false;  // the campaign was stopping: its outputs are not a result
};
// Why a finished run's outputs are not to be judged at all: "interrupted", "killed after the <what> timeout
// of 10.2 min (wall)"; "" otherwise. `what` names the run: "episode", "trial".
std::string StoppedJobError(const FinishedJob& job, const std::string& what);

enum class JobOutcome { kGood, kBad, kError };
struct JobVerdict {
  JobOutcome outcome = JobOutcome::kError;
  std::string event;  // the progress line of the finished run
  std::string stop;   // non-empty: the campaign stops (e.g. a result file could not be written), said first
};

// The program's side of the loop.
class JobSource {
 public:
  virtual ~JobSource() = default;
  // The key of a run that may start now; nullopt when none is left or each waits for a running one. No side
  // effect that Prepare does not undo: the loop may peek and then find no free domain.
  virtual std::optional<std::size_t> Peek() = 0;
  // The run `key` (from Peek) on DDS domain `domain` (-1 when the loop takes none). nullopt with *error set
  // when it cannot be prepared: the loop prints *error and goes on with the next run.
  virtual std::optional<JobLaunch> Prepare(std::size_t key, int domain, std::string* error) = 0;
  // Records a finished run (its result line, or its error line) and says what it was.
  virtual JobVerdict Finish(const FinishedJob& job) = 0;
};

struct JobLoopOptions {
  std::string program;  // message prefix, "locomanip bench terrain"
  std::size_t jobs = 1;
  bool lock_domains = true;  // false: the runs take no DDS domain (a deployment without `dds_domain`)
  int domain_first = 0, domain_last = 0;  // [first, last), and ≤ kMaxDdsDomain
  std::string lock_dir;
  std::string domain_wait_message;  // said once when no domain is free (the loop then waits)
  std::string interrupt_message;    // said once on SIGINT/SIGTERM
  CampaignCounts counts;            // total, total_is_estimate and the words of the status line
  double poll_s = 0.2;              // between two looks at the running children
  // Whether the campaign is to stop; default runtime::StopRequested() (the signal handlers are the caller's:
  // runtime::InstallStopSignalHandlers).
  std::function<bool()> stop_requested;
};

struct JobLoopResult {
  std::size_t finished = 0, good = 0, bad = 0, errors = 0;
  bool interrupted = false;  // a signal, a failed fork or a verdict's stop
};

// Runs until the source has nothing left and every child has ended, or until stopped (then the running
// children are terminated and reaped).
JobLoopResult RunJobs(JobSource& source, const JobLoopOptions& options, ProgressPrinter& progress);

}  // namespace locomanip::tools::bench
