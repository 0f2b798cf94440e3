#include "tools/bench/campaign_process.hpp"

#include <fcntl.h>
#include <limits.h>
#include <sys/file.h>
#include <unistd.h>

#include <cmath>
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

int AcquireDomain(int first, int last, const std::string& lock_dir, int* fd_out) {
  for (int d = first; d < last && d <= kMaxDdsDomain; ++d) {
    const std::string path = lock_dir + "/locomanip-dds-domain-" + std::to_string(d) + ".lock";
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      *fd_out = fd;
      return d;
    }
    ::close(fd);
  }
  return -1;
}

std::string DefaultLockDir() {
  for (const char* dir : {"/run/lock", "/tmp"})
    if (::access(dir, W_OK | X_OK) == 0) return dir;
  return ".";
}

void CleanupStack(const std::string& stack) {
  ipc::UnlinkStack(stack);
  for (const char* end : {"device", "master"}) {
    std::error_code ec;
    fs::remove("/tmp/locomanip-kinova-arm-" + stack + "." + end + ".sock", ec);
  }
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
