// Runs a real supervisor process with a deployment written by the test, and observes it through the same
// shared memory `locomanip health` reads. Everything is real processes; nothing is mocked.
#pragma once

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <string>
#include <thread>

#include "ipc/segment.hpp"
#include "record/json.hpp"
#include "shell_command.hpp"
#include "tools/common/stack_snapshot.hpp"

namespace locomanip::test {

// The first member named `key`, in document order at any depth, of a parsed JSON document; nullptr if none.
inline const record::Json* FindMember(const record::Json& j, const std::string& key) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (it.key() == key) return &*it;
      if (const record::Json* inner = FindMember(*it, key)) return inner;
    }
  } else if (j.is_array()) {
    for (const auto& e : j)
      if (const record::Json* inner = FindMember(e, key)) return inner;
  }
  return nullptr;
}
// The JSON text (e.g. run's summary) parsed; text that is not JSON fails the calling test.
inline record::Json ParseOrFail(const std::string& json) {
  record::Json j;
  std::string error;
  if (!record::ParseJson(json, &j, &error))
    ADD_FAILURE() << "not JSON (" << error << "): " << json.substr(0, 200);
  return j;
}
// The number at `key` (the first member of that name, at any depth; NaN if absent, null or not a number).
inline double JsonNumber(const std::string& json, const std::string& key) {
  const record::Json j = ParseOrFail(json);
  const record::Json* v = FindMember(j, key);
  return v != nullptr && v->is_number() ? v->get<double>() : std::nan("");
}
// The boolean at `key`. A missing key or a value that is not true/false fails the calling test (so that
// EXPECT_FALSE(JsonBool(json, "fell")) cannot pass because the summary stopped writing "fell").
inline bool JsonBool(const std::string& json, const std::string& key) {
  const record::Json j = ParseOrFail(json);
  const record::Json* v = FindMember(j, key);
  if (v == nullptr) {
    ADD_FAILURE() << "summary has no key \"" << key << "\"";
    return false;
  }
  if (!v->is_boolean()) {
    ADD_FAILURE() << "summary key \"" << key << "\" is not a boolean: " << record::DumpJson(*v);
    return false;
  }
  return v->get<bool>();
}

inline std::string BinDir() {
  return std::getenv("LOCOMANIP_BIN_DIR");
}
inline std::string TestBinDir() {
  return std::getenv("LOCOMANIP_TEST_DIR");
}

// The simulated robot under the supervisor on the lockstep clock, for full-chain tests: the simulator
// (stand_up scenario: lying start), both drivers, `extra_processes` (YAML list items, inserted before the
// controller) and the stand controller. `domain` is a DDS domain of the test's own, so parallel tests do not
// hear each other.
inline std::string SimulatedStandDeployment(int domain, int startup_timeout_s,
                                            const std::string& extra_processes = "") {
  const std::string dom = std::to_string(domain);
  return R"(stack: {stack}
mode: simulation
clock: lockstep
supervisor: {startup_timeout_s: )" +
         std::to_string(startup_timeout_s) + R"(, hang_timeout_s: 3, auto_arm: true, evict_after_s: 10}
processes:
  - name: sim
    executable: {bin}/locomanip-sim
    rate_hz: 1000
    clock_master: true
    args: ["--scenario", ")" +
         std::string(std::getenv("LOCOMANIP_SOURCE_DIR")) +
         R"(/config/scenarios/stand_up.yaml", "--duration", "0", "--dds-domain", ")" + dom + R"("]
  - name: go2-driver
    executable: {bin}/locomanip-go2-driver
    rate_hz: 500
    rank: 0
    args: ["--domain", ")" +
         dom + R"(", "--check-head"]
  - name: kinova-driver
    executable: {bin}/locomanip-kinova-driver
    rate_hz: 500
    rank: 0
)" + extra_processes +
         R"(  - name: stand
    executable: {bin}/locomanip-stand
    rate_hz: 500
    rank: 3
    args: ["--stand-up-s", "2.0"]
)";
}

class StackHarness {
 public:
  // `yaml` may use {stack} and {test_bin} and {bin} placeholders.
  explicit StackHarness(std::string yaml, std::vector<std::string> env = {}) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    stack_ = "s" + std::to_string(::getpid()) + "_" + std::string(info->name()).substr(0, 16);
    ipc::UnlinkStack(stack_);
    Replace(yaml, "{stack}", stack_);
    Replace(yaml, "{test_bin}", TestBinDir());
    Replace(yaml, "{bin}", BinDir());
    dir_ = "/tmp/locomanip_test_" + stack_;
    std::system(("mkdir -p " + dir_).c_str());
    config_ = dir_ + "/deploy.yaml";
    std::ofstream(config_) << yaml;
    log_ = dir_ + "/supervisor.log";
    env_ = std::move(env);
  }
  ~StackHarness() {
    Stop();
    ipc::UnlinkStack(stack_);
  }

  void Start(std::vector<std::string> extra_args = {}) {
    pid_ = fork();
    if (pid_ == 0) {
      FILE* log = std::fopen(log_.c_str(), "w");
      if (log) {
        dup2(fileno(log), 1);
        dup2(fileno(log), 2);
      }
      for (const auto& e : env_) putenv(const_cast<char*>(e.c_str()));
      std::vector<std::string> args{BinDir() + "/locomanip-supervisor", "--config", config_};
      for (auto& a : extra_args) args.push_back(a);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
  }

  // SIGTERM and wait; returns the supervisor's exit code.
  int Stop() {
    if (pid_ <= 0) return -1;
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  tools::StackSnapshot Snapshot() const { return tools::TakeSnapshot(stack_); }

  // Polls until pred(snapshot) holds; returns the snapshot that satisfied it (or the last one on timeout).
  bool WaitFor(const std::function<bool(const tools::StackSnapshot&)>& pred, double timeout_s,
               tools::StackSnapshot* out = nullptr) const {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    tools::StackSnapshot s;
    while (std::chrono::steady_clock::now() < deadline) {
      s = Snapshot();
      if (pred(s)) {
        if (out) *out = s;
        return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (out) *out = s;
    return false;
  }

  const tools::ProcessSnapshot* Process(const tools::StackSnapshot& s, const std::string& name) const {
    for (const auto& p : s.processes)
      if (name == p.supervised.name) return &p;
    return nullptr;
  }

  std::string Log() const {
    std::ifstream in(log_);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  std::string Cli(const std::string& args) const {
    return BinDir() + "/locomanip " + args + " --stack " + stack_;
  }
  const std::string& stack() const { return stack_; }
  const std::string& config() const { return config_; }
  pid_t pid() const { return pid_; }

 private:
  static void Replace(std::string& s, const std::string& from, const std::string& to) {
    for (std::size_t at; (at = s.find(from)) != std::string::npos;) s.replace(at, from.size(), to);
  }
  std::string stack_, dir_, config_, log_;
  std::vector<std::string> env_;
  pid_t pid_ = -1;
};

}  // namespace locomanip::test
