// Runs a shell command for the tests that drive the executables: its exit code and its output.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace locomanip::test {

struct CommandResult {
  int exit_code = -1;  // the command's exit status; 128 + the signal when a signal ended it; -1: not started
  std::string output;  // stdout, and stderr unless separate_stderr
};

inline CommandResult RunShell(const std::string& command, bool separate_stderr = false) {
  CommandResult r;
  FILE* p = ::popen((separate_stderr ? command : command + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof(buf), p)) > 0;) r.output.append(buf, n);
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : WIFSIGNALED(status) ? 128 + WTERMSIG(status) : -1;
  return r;
}

}  // namespace locomanip::test
