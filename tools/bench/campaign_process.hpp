// What the campaign programs (locomanip-bench-terrain, locomanip-bench-robustness) share to run many
// `locomanip run`s as child processes on one host: result files appended or replaced atomically, a child in
// its own process group, a host-wide DDS domain lock per running stack, and the clean-up of a stack's
// leftovers. Set-up / orchestration code: none of it runs in a control loop.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

#include "tools/common/dds_domain_lock.hpp"
#include "tools/common/install_paths.hpp"

namespace locomanip::tools::bench {

using tools::FindDefaultConfig;  // config/sim.yaml here, beside the build, in the source tree, or in
                                 // /etc/locomanip
using tools::SelfDirectory;  // the directory of this executable (its siblings: locomanip, the plot scripts)

// The host-wide DDS domain locks (tools/common/dds_domain_lock.hpp): one domain per running child.
using tools::AcquireDomain;
using tools::DefaultLockDir;
using tools::kMaxDdsDomain;

std::string ReadFile(const std::string& path);                           // "" if unreadable
bool WriteFileAtomic(const std::string& path, const std::string& text);  // temp file + rename
// One line with a single write(2) on O_APPEND: lines of concurrent writers never interleave.
bool AppendLine(const std::string& path, const std::string& line);
std::string Duration(double s);  // "42 s", "3.5 min", "1.2 h"; "?" if unknown
double NowS();                   // CLOCK_MONOTONIC, s

// Progress on stderr for a campaign: on a terminal the status line is redrawn in place at most once a second,
// otherwise (a log file) printed as its own line at most once a minute; events are whole lines that never mix
// with a half-drawn status line. Finish() ends the redrawn line.
class ProgressPrinter {
 public:
  ProgressPrinter();
  bool tty() const noexcept { return tty_; }
  void Status(const std::string& line, bool force);
  void Event(const std::string& text);
  void Finish();

 private:
  bool tty_;
  double last_status_s_ = -1e9;
};

// The status line of a campaign: "[finished/total] G good, B bad, E errors | R running | elapsed, ETA", the
// ETA being the wall time per finished run so far times the runs left (at the parallelism achieved so far).
struct CampaignCounts {
  std::size_t finished = 0, total = 0, good = 0, bad = 0, errors = 0, running = 0;
  bool total_is_estimate = false;  // bisections: the number of trials is known only roughly ("~")
  const char* good_word = "ok";
  const char* bad_word = "failed";
};
std::string CampaignStatusLine(const CampaignCounts& c, double elapsed_s);

// fork + exec of argv in its own process group (a stuck child is killed with its supervisor and stack), stdin
// from /dev/null, stdout and stderr to log_path. Returns the pid, -1 if fork failed; exit 127 if exec failed.
pid_t Launch(const std::vector<std::string>& argv, const std::string& log_path);

// path removed with its contents and created empty (a trial's folder before its launch; errors surface as the
// child's missing outputs).
void ResetDirectory(const std::string& path);

// Shared-memory segments and the stand-in CAN link sockets a killed stack may leave behind.
void CleanupStack(const std::string& stack);

// One `locomanip run` child of a campaign and what it holds while it runs: its process group, the DDS domain
// lock (optional), its stack name and its result folder. Both campaign programs keep their own bookkeeping
// (seed, suite, trial) beside it. Plain data: copied into the programs' job lists, never owns beyond Poll.
class ChildRun {
 public:
  static constexpr double kKillGraceS = 60;  // SIGTERM → SIGKILL of the whole process group

  // Removes the leftovers of an earlier stack of that name, writes run_dir_abs/command.txt (argv joined by
  // spaces) and launches argv with its output in run_dir_abs/run.log (the folder: see ResetDirectory).
  // The domain lock fd (-1: none) is held from here on. false: fork failed (errno set); the lock is released.
  bool Start(const std::vector<std::string>& argv, const std::string& run_dir_abs, const std::string& stack,
             int domain, int domain_fd);
  // Non-blocking. While the child runs: SIGTERM once it is older than timeout_s, SIGKILL to its process group
  // kKillGraceS later; returns false. Once it has exited: its stack is cleaned up, the domain released, *rc
  // is its exit code (128 + signal; -1 if unknown); returns true. Call again only after Start.
  bool Poll(double timeout_s, int* rc);
  // SIGTERM now (an interrupted campaign); SIGKILL of the group follows kKillGraceS later in Poll.
  void Terminate();

  bool timed_out() const noexcept { return timed_out_; }  // the wall limit sent the SIGTERM
  double wall_s() const;                                  // since Start
  int domain() const noexcept { return domain_; }
  const std::string& run_dir_abs() const noexcept { return run_dir_abs_; }

 private:
  void Release();
  pid_t pid_ = -1;
  int domain_ = -1, domain_fd_ = -1;
  double start_s_ = 0, term_s_ = -1;  // term_s_: when SIGTERM was sent (-1: not yet)
  bool timed_out_ = false, kill_sent_ = false;
  std::string run_dir_abs_, stack_;
};

}  // namespace locomanip::tools::bench
