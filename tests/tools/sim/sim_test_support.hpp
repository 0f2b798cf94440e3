// Helpers of the simulator tests: a unique stack per test (removed afterwards), scenario files written on the
// fly, the locomanip-sim executable as a child process, and a reader for its JSON summary.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "daemon/runtime/clock.hpp"
#include "ipc/segment.hpp"
#include "record/json.hpp"

namespace locomanip::sim::test {

inline std::string SourceDir() { return std::getenv("LOCOMANIP_SOURCE_DIR"); }
inline std::string BinDir() { return std::getenv("LOCOMANIP_BIN_DIR"); }
inline std::string TestDir() { return std::getenv("LOCOMANIP_TEST_DIR"); }
inline std::string ScenarioPath(const std::string& name) { return SourceDir() + "/config/scenarios/" + name; }

// A short unique stack name (it also names the CAN link, whose socket path must stay under 108 bytes).
class TestStack {
 public:
  explicit TestStack(const std::string& tag) : name_("sim" + tag + std::to_string(::getpid())) {
    ipc::UnlinkStack(name_);
  }
  ~TestStack() { ipc::UnlinkStack(name_); }
  const std::string& name() const { return name_; }

 private:
  std::string name_;
};

inline std::string WriteTempFile(const std::string& name, const std::string& text) {
  const std::string path = TestDir() + "/" + name + "." + std::to_string(::getpid());
  std::ofstream(path) << text;
  return path;
}

// locomanip-sim as a child process; stdout and stderr go to a log file read back by output().
class SimProcess {
 public:
  explicit SimProcess(std::vector<std::string> args, const std::string& tag = "sim") {
    log_ = TestDir() + "/" + tag + "." + std::to_string(::getpid()) + ".log";
    const std::string exe = BinDir() + "/locomanip-sim";
    args.insert(args.begin(), exe);
    pid_ = fork();
    if (pid_ == 0) {
      const int fd = open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(exe.c_str(), argv.data());
      _exit(127);
    }
  }
  ~SimProcess() {
    if (pid_ > 0 && !exited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  // Waits for the child to end by itself; returns its exit status, or -1 on timeout (then kills it).
  int Wait(std::chrono::seconds timeout = std::chrono::seconds(120)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        exited_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    exited_ = true;
    return -1;
  }
  // SIGTERM (the simulator writes its summary), then Wait.
  int Stop() {
    kill(pid_, SIGTERM);
    return Wait(std::chrono::seconds(30));
  }
  std::string output() const {
    std::ifstream in(log_);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
  std::string log_;
};

// The JSON object of --summary-json, one level: key → value text (strings without their quotes, every other
// value as compact JSON: "true", "12.5", "null", "{...}"), read with the project's JSON library. A file that
// is not one JSON object is a test failure, and an empty map.
inline std::map<std::string, std::string> ReadSummary(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  record::Json json;
  std::string error;
  std::map<std::string, std::string> out;
  if (!record::ParseJson(ss.str(), &json, &error) || !json.is_object()) {
    ADD_FAILURE() << path << " is not a JSON object: " << (error.empty() ? "not an object" : error);
    return out;
  }
  for (const auto& [key, value] : json.items())
    out[key] = value.is_string() ? value.get<std::string>() : record::DumpJson(value);
  return out;
}

inline double Num(const std::map<std::string, std::string>& m, const std::string& key) {
  auto it = m.find(key);
  if (it == m.end()) {
    ADD_FAILURE() << "summary has no key " << key;
    return -1;
  }
  return std::stod(it->second);
}

}  // namespace locomanip::sim::test
