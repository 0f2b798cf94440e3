#include "tools/bench/campaign_jobs.hpp"

#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

#include "daemon/runtime/clock.hpp"

namespace locomanip::tools::bench {

std::string StoppedJobError(const FinishedJob& job, const std::string& what) {
  if (job.interrupted) return "interrupted";
  if (job.timed_out) return "killed after the " + what + " timeout of " + Duration(job.timeout_s) + " (wall)";
  return "";
}

namespace {

struct RunningJob {
  std::size_t key = 0;
  double timeout_s = 0;
  ChildRun child;
};

class JobLoop {
 public:
  JobLoop(JobSource& source, const JobLoopOptions& options, ProgressPrinter& progress)
      : source_(source), options_(options), progress_(progress), t0_(NowS()) {}

  JobLoopResult Run() {
    const auto stop_requested =
        options_.stop_requested ? options_.stop_requested : [] { return runtime::StopRequested().load(); };
    while (true) {
      if (stop_requested()) result_.interrupted = true;
      if (result_.interrupted && !forwarded_) {
        forwarded_ = true;
        progress_.Event(options_.interrupt_message);
        for (auto& j : running_) j.child.Terminate();
      }
      LaunchIntoFreeSlots();
      if (running_.empty() && (result_.interrupted || !source_.Peek())) break;
      ReapFinished();
      Status(false);
      std::this_thread::sleep_for(std::chrono::duration<double>(options_.poll_s));
    }
    progress_.Finish();
    return result_;
  }

 private:
  void LaunchIntoFreeSlots() {
    while (!result_.interrupted && running_.size() < options_.jobs) {
      const std::optional<std::size_t> key = source_.Peek();
      if (!key) return;
      int domain = -1, domain_fd = -1;
      if (options_.lock_domains) {
        domain = AcquireDomain(options_.domain_first, options_.domain_last, options_.lock_dir, &domain_fd);
        if (domain < 0) {
          if (!domain_wait_reported_) progress_.Event(options_.domain_wait_message);
          domain_wait_reported_ = true;
          return;
        }
      }
      std::string error;
      const std::optional<JobLaunch> launch = source_.Prepare(*key, domain, &error);
      if (!launch) {
        if (domain_fd >= 0) ::close(domain_fd);
        progress_.Event(error);
        continue;
      }
      RunningJob job{*key, launch->timeout_s, ChildRun{}};
      if (!job.child.Start(launch->argv, launch->run_dir_abs, launch->stack, domain, domain_fd)) {
        progress_.Event(options_.program + ": fork failed: " + std::strerror(errno));
        result_.interrupted = true;
        return;
      }
      running_.push_back(std::move(job));
    }
  }

  void ReapFinished() {
    for (std::size_t i = 0; i < running_.size();) {
      RunningJob& j = running_[i];
      int rc = -1;
      if (!j.child.Poll(j.timeout_s, &rc)) {
        ++i;
        continue;
      }
      FinishedJob done{j.key,
                       rc,
                       j.child.wall_s(),
                       j.child.run_dir_abs(),
                       j.timeout_s,
                       j.child.timed_out(),
                       result_.interrupted};
      ++result_.finished;
      running_.erase(running_.begin() + static_cast<std::ptrdiff_t>(i));
      const JobVerdict v = source_.Finish(done);
      if (!v.stop.empty()) {
        progress_.Event(v.stop);
        result_.interrupted = true;
      }
      if (v.outcome == JobOutcome::kGood) ++result_.good;
      if (v.outcome == JobOutcome::kBad) ++result_.bad;
      if (v.outcome == JobOutcome::kError) ++result_.errors;
      progress_.Event(v.event);
      Status(true);
    }
  }

  void Status(bool force) {
    CampaignCounts c = options_.counts;
    c.finished = result_.finished;
    c.good = result_.good;
    c.bad = result_.bad;
    c.errors = result_.errors;
    c.running = running_.size();
    progress_.Status(CampaignStatusLine(c, NowS() - t0_), force);
  }

  JobSource& source_;
  const JobLoopOptions& options_;
  ProgressPrinter& progress_;
  const double t0_;
  std::vector<RunningJob> running_;
  JobLoopResult result_;
  bool forwarded_ = false, domain_wait_reported_ = false;
};

}  // namespace

JobLoopResult RunJobs(JobSource& source, const JobLoopOptions& options, ProgressPrinter& progress) {
  return JobLoop(source, options, progress).Run();
}

}  // namespace locomanip::tools::bench
