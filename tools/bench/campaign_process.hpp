// What the campaign programs (locomanip-bench-terrain, locomanip-bench-robustness) share to run many
// `locomanip run`s as child processes on one host: result files appended or replaced atomically, a child in
// its own process group, a host-wide DDS domain lock per running stack, and the clean-up of a stack's
// leftovers. Set-up / orchestration code: none of it runs in a control loop.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

#include "tools/common/install_paths.hpp"

namespace locomanip::tools::bench {

using tools::FindDefaultConfig;  // config/sim.yaml here, beside the build, in the source tree, or in
                                 // /etc/locomanip
using tools::SelfDirectory;  // the directory of this executable (its siblings: locomanip, the plot scripts)

inline constexpr int kMaxDdsDomain =
    232;  // RTPS port mapping: 7400 + 250 * domain + offsets must stay below 65536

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

// fork + exec of argv in its own process group (a stuck child is killed with its supervisor and stack), stdin
// from /dev/null, stdout and stderr to log_path. Returns the pid, -1 if fork failed; exit 127 if exec failed.
pid_t Launch(const std::vector<std::string>& argv, const std::string& log_path);

// A DDS domain for one child: the first of [first, last) (and ≤ kMaxDdsDomain) whose lock file in lock_dir
// this process can flock. Held (fd open) while the child runs, released on close or when the process dies, so
// concurrent benches on one host (shards of GNU parallel, Slurm array tasks sharing a node) never share a
// domain. Returns -1 if none is free.
int AcquireDomain(int first, int last, const std::string& lock_dir, int* fd_out);
std::string DefaultLockDir();  // /run/lock, else /tmp, else .

// Shared-memory segments and the stand-in CAN link sockets a killed stack may leave behind.
void CleanupStack(const std::string& stack);

}  // namespace locomanip::tools::bench
