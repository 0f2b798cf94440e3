#include "tools/check/process_args_check.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "daemon/runtime/clock.hpp"
#include "daemon/supervisor/process_command_line.hpp"

namespace locomanip::tools {
namespace {

struct ChildRun {
  bool started = false;   // fork and exec worked
  bool timed_out = false;
  int exit_code = -1;     // -1: killed by a signal
  std::string output;     // stdout and stderr, in order
};

// Runs argv with stdout+stderr captured, killing it after `timeout`.
ChildRun RunCaptured(const std::vector<std::string>& argv, std::chrono::milliseconds timeout) {
  ChildRun run;
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) return run;
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    return run;
  }
  if (pid == 0) {
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    const char* reason = std::strerror(errno);
    (void)!write(STDERR_FILENO, "cannot execute: ", 16);
    (void)!write(STDERR_FILENO, reason, std::strlen(reason));
    _exit(127);
  }
  close(fds[1]);
  run.started = true;
  const int64_t deadline = runtime::MonotonicNowNs() + static_cast<int64_t>(timeout.count()) * 1000000;
  char buf[4096];
  for (;;) {
    const int64_t left_ms = (deadline - runtime::MonotonicNowNs()) / 1000000;
    if (left_ms <= 0) {
      run.timed_out = true;
      kill(pid, SIGKILL);
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int r = poll(&p, 1, static_cast<int>(left_ms));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) continue;
    const ssize_t n = read(fds[0], buf, sizeof(buf));
    if (n > 0) {
      if (run.output.size() < 65536) run.output.append(buf, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    break;  // EOF: the child closed its output (it exited)
  }
  close(fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

// The child's message, on one line, short enough for a finding.
std::string OneLine(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  while (!text.empty() && text.back() == ' ') text.pop_back();
  if (text.size() > 300) text = text.substr(0, 300) + "...";
  return text;
}

bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// "" when the process's command line is accepted, otherwise what is wrong with it.
std::string ProblemOf(const daemon::DeploymentConfig& config, const daemon::ProcessConfig& p,
                      const std::string& bin_dir, std::chrono::milliseconds timeout) {
  std::vector<std::string> argv = daemon::ProcessCommandLine(config, p, bin_dir);
  if (access(argv[0].c_str(), X_OK) != 0)
    return "executable " + argv[0] + " not found or not executable (" + std::strerror(errno) + ")";
  for (std::size_t i = 1; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    struct stat st {};
    if ((EndsWith(a, ".yaml") || EndsWith(a, ".yml")) && stat(a.c_str(), &st) != 0)
      return "argument " + a + ": no such file";
  }
  const ChildRun help = RunCaptured({argv[0], "--help"}, timeout);
  if (help.output.find("--check-args") == std::string::npos)
    return argv[0] + " --help lists no --check-args: not a locomanip process, or too old (not started)";
  argv.push_back("--check-args");
  const ChildRun run = RunCaptured(argv, timeout);
  if (!run.started) return "could not start " + argv[0];
  if (run.timed_out) return "did not answer --check-args within " + std::to_string(timeout.count()) + " ms";
  if (run.exit_code != 0)
    return "refuses its command line (exit " + std::to_string(run.exit_code) + "): " + OneLine(run.output);
  return "";
}

}  // namespace

preflight::Finding CheckProcessArguments(const daemon::DeploymentConfig& config, const std::string& bin_dir,
                                         std::chrono::milliseconds timeout) {
  preflight::Finding f;
  f.check = "config.processes";
  const std::string file = config.source_path.empty() ? "the deployment" : config.source_path;
  if (config.processes.empty()) {
    f.status = preflight::Status::kProblem;
    f.detail = file + " lists no processes: the supervisor would run nothing";
    f.fix = "list the stack's processes under processes: (config/robot.yaml, docs/robot.md)";
    return f;
  }
  std::string problems, failed;
  for (const auto& p : config.processes) {
    const std::string why = ProblemOf(config, p, bin_dir, timeout);
    if (why.empty()) continue;
    problems += (problems.empty() ? "" : "; ") + p.name + ": " + why;
    failed += (failed.empty() ? "" : ", ") + p.name;
  }
  if (problems.empty()) {
    f.detail = std::to_string(config.processes.size()) +
               " processes accept their command lines (each started with --check-args, executables in " +
               bin_dir + ")";
    return f;
  }
  f.status = preflight::Status::kProblem;
  f.detail = problems;
  f.fix = "correct executable: / args: of " + failed + " under processes: in " + file +
          " (each program's --help lists its options)";
  return f;
}

}  // namespace locomanip::tools
