#include "tools/bench/campaign_process.hpp"

#include <fcntl.h>
#include <limits.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "daemon/runtime/clock.hpp"
#include "ipc/segment.hpp"
#include "tools/common/child_process.hpp"

namespace locomanip::tools::bench {

namespace fs = std::filesystem;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool WriteFileAtomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp);
    if (!out) return false;
    out << text;
    if (!out) return false;
  }
  return std::rename(tmp.c_str(), path.c_str()) == 0;
}

bool AppendLine(const std::string& path, const std::string& line) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd < 0) return false;
  const std::string text = line + "\n";
  const ssize_t n = ::write(fd, text.data(), text.size());
  ::fsync(fd);
  ::close(fd);
  return n == static_cast<ssize_t>(text.size());
}

std::string Duration(double s) {
  char buf[32];
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 120)
    std::snprintf(buf, sizeof(buf), "%.0f s", s);
  else if (s < 7200)
    std::snprintf(buf, sizeof(buf), "%.1f min", s / 60);
  else
    std::snprintf(buf, sizeof(buf), "%.1f h", s / 3600);
  return buf;
}

double NowS() {
  return static_cast<double>(runtime::MonotonicNowNs()) / 1e9;
}

std::string CampaignStatusLine(const CampaignCounts& c, double elapsed_s) {
  const double left = static_cast<double>(c.total > c.finished ? c.total - c.finished : 0);
  const double eta = c.finished > 0 ? elapsed_s / static_cast<double>(c.finished) * left : NAN;
  char buf[256];
  std::snprintf(buf, sizeof(buf), "[%zu/%s%zu] %zu %s, %zu %s, %zu errors | %zu running | %s elapsed, ETA %s",
                c.finished, c.total_is_estimate ? "~" : "", c.total, c.good, c.good_word, c.bad, c.bad_word,
                c.errors, c.running, Duration(elapsed_s).c_str(), Duration(eta).c_str());
  return buf;
}

pid_t Launch(const std::vector<std::string>& argv, const std::string& log_path) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    RedirectOutputToFile(log_path);
    const int null = ::open("/dev/null", O_RDONLY);
    if (null >= 0) {
      ::dup2(null, 0);
      ::close(null);
    }
    ExecOrExit127(argv);
  }
  if (pid > 0) ::setpgid(pid, pid);
  return pid;
}

void ResetDirectory(const std::string& path) {
  std::error_code ec;
  fs::remove_all(path, ec);
  fs::create_directories(path, ec);
}

void CleanupStack(const std::string& stack) {
  ipc::UnlinkStack(stack);
  for (const char* end : {"device", "master"}) {
    std::error_code ec;
    fs::remove("/tmp/locomanip-kinova-arm-" + stack + "." + end + ".sock", ec);
  }
}

bool ChildRun::Start(const std::vector<std::string>& argv, const std::string& run_dir_abs,
                     const std::string& stack, int domain, int domain_fd) {
  run_dir_abs_ = run_dir_abs;
  stack_ = stack;
  domain_ = domain;
  domain_fd_ = domain_fd;
  term_s_ = -1;
  timed_out_ = kill_sent_ = false;
  CleanupStack(stack);
  {
    std::string cmd;
    for (const auto& a : argv) cmd += (cmd.empty() ? "" : " ") + a;
    std::ofstream(run_dir_abs + "/command.txt") << cmd << "\n";
  }
  start_s_ = NowS();
  pid_ = Launch(argv, run_dir_abs + "/run.log");
  if (pid_ < 0) {
    const int saved = errno;
    Release();
    errno = saved;
    return false;
  }
  return true;
}

bool ChildRun::Poll(double timeout_s, int* rc) {
  int status = 0;
  pid_t r;
  do {
    r = ::waitpid(pid_, &status, WNOHANG);
  } while (r < 0 && errno == EINTR);
  if (r == 0) {
    const double now = NowS();
    if (term_s_ < 0 && now - start_s_ > timeout_s) {
      timed_out_ = true;
      Terminate();
    } else if (term_s_ >= 0 && !kill_sent_ && now - term_s_ > kKillGraceS) {
      ::kill(-pid_, SIGKILL);  // the child's whole process group (supervisor and stack)
      kill_sent_ = true;
    }
    return false;
  }
  *rc = r < 0 ? -1 : (WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status));
  if (kill_sent_) ::kill(-pid_, SIGKILL);  // whatever of the group outlived its leader
  CleanupStack(stack_);
  Release();
  return true;
}

void ChildRun::Terminate() {
  if (term_s_ >= 0 || pid_ <= 0) return;
  ::kill(pid_, SIGTERM);
  term_s_ = NowS();
}

double ChildRun::wall_s() const {
  return NowS() - start_s_;
}

void ChildRun::Release() {
  if (domain_fd_ >= 0) ::close(domain_fd_);  // the domain is free again
  domain_fd_ = -1;
}

ProgressPrinter::ProgressPrinter() : tty_(::isatty(2) != 0) {}

void ProgressPrinter::Status(const std::string& line, bool force) {
  const double now = NowS();
  if (!force && now - last_status_s_ < (tty_ ? 1.0 : 60.0)) return;
  if (tty_)
    std::fprintf(stderr, "\r%-110s", line.c_str());
  else
    std::fprintf(stderr, "%s\n", line.c_str());
  last_status_s_ = now;
}

void ProgressPrinter::Event(const std::string& text) {
  if (tty_) std::fprintf(stderr, "\r%-110s\r", "");
  std::fprintf(stderr, "%s\n", text.c_str());
}

void ProgressPrinter::Finish() {
  if (tty_) std::fprintf(stderr, "\n");
}

}  // namespace locomanip::tools::bench
