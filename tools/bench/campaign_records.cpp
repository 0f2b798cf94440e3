#include "tools/bench/campaign_records.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>

#include "tools/bench/campaign_process.hpp"

namespace locomanip::tools::bench {

std::string ErrorRecordJson(const std::function<void(JsonWriter&)>& identity, const std::string& error,
                            int exit_code, const std::string& run_dir, double wall_time_s) {
  JsonWriter w;
  w.BeginObject();
  identity(w);
  w.Field("error", error);
  w.Field("exit_code", exit_code);
  w.Field("run_dir", run_dir);
  w.Field("wall_time_s", wall_time_s);
  w.EndObject();
  return w.str();
}

std::string JsonQuoted(const std::string& s) {
  JsonWriter w;
  w.Value(s);
  return w.str();
}

std::string JsonStringArray(const std::vector<std::string>& v) {
  JsonWriter w;
  w.BeginArray();
  for (const auto& s : v) w.Value(s);
  w.EndArray();
  return w.str();
}

int RunSiblingPlot(const std::string& prog, const std::string& program_name, const std::string& out_dir) {
  const std::string program = SelfDirectory() + "/" + program_name;
  if (::access(program.c_str(), X_OK) != 0) {
    std::fprintf(stderr, "%s: warning: no plots: %s is missing\n", prog.c_str(), program.c_str());
    return -1;
  }
  const pid_t pid = Launch({program, out_dir}, out_dir + "/plot.log");
  int status = 0;
  while (pid > 0 && ::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  const int rc = pid < 0 ? 127 : WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  if (rc == 3)
    std::fprintf(stderr, "%s: warning: no plots: python3 matplotlib is not available (python3-matplotlib)\n",
                 prog.c_str());
  return rc;
}

}  // namespace locomanip::tools::bench
