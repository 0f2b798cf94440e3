// `locomanip bench robustness` end to end on the real stack (config/sim.yaml, lockstep clock): a tiny suite
// pair, one 1.5 s plain run and a 2-trial bisection of a 0.1 s push at t = 0.5 s. Claims:
//   - trials.jsonl has one line per trial with the documented keys (suite, controller, parameter value, pass,
//   the
//     failed criterion with its value, the run folder, which holds the run's summary.json and series.csv);
//     summary.json (--json on stdout too) has the suites with their bracket, report.md the table;
//   - the bisection's second value follows from the first result (sequential per search);
//   - determinism: the same suites in another folder give the same values, verdicts and final state hashes;
//   - --resume runs nothing new; without it a folder with results is refused; a broken suite is refused (exit
//   2)
//     with its file and key;
//   - the trials run in the realistic world by default, and a folder resumed under another world reuses none.
// Behaviour only, never timing.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "read_file.hpp"
#include "shell_command.hpp"
#include "tools/bench/robustness_results.hpp"

namespace locomanip::tools::bench {
namespace {

using ::locomanip::test::ReadFile;

namespace fs = std::filesystem;

std::string Env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

using ::locomanip::test::CommandResult;
// stdout only: the tests parse it (stderr carries the progress lines).
CommandResult Shell(const std::string& cmd) {
  return ::locomanip::test::RunShell(cmd, /*separate_stderr=*/true);
}


class TempDir {
 public:
  explicit TempDir(const std::string& tag)
      : path_(Env("LOCOMANIP_TEST_DIR") + "/" + tag + "." + std::to_string(::getpid())) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    if (!::testing::Test::HasFailure()) fs::remove_all(path_);  // kept for inspection when a claim failed
  }
  const std::string& path() const { return path_; }
  std::string Write(const std::string& name, const std::string& text) const {
    std::ofstream(path_ + "/" + name) << text;
    return path_ + "/" + name;
  }

 private:
  std::string path_;
};

std::string Bench() {
  return Env("LOCOMANIP_BIN_DIR") + "/locomanip-bench-robustness --config " + Env("LOCOMANIP_SOURCE_DIR") +
         "/config/sim.yaml --dds-domains 30:40 --no-plot";
}

// The bench, run again (it resumes) while it exits 1 with errors: the supervisor's wall-clock checks can make
// a trial on an overloaded machine an error (never a result), and the next invocation runs it again.
CommandResult BenchUntilComplete(const std::string& args) {
  CommandResult r;
  for (int attempt = 0; attempt < 4; ++attempt) {
    r = Shell(Bench() + args + (attempt ? " --resume" : "") + " 2>&1");
    if (r.exit_code != 1 || r.output.find("ERROR") == std::string::npos) break;
  }
  return r;
}

std::map<std::string, Trial> ByTrial(const std::string& out) {
  std::vector<std::string> warnings;
  std::map<std::string, Trial> m;
  for (const auto& t : ReadTrials(out + "/trials.jsonl", &warnings)) m[t.suite + "/" + t.trial] = t;
  EXPECT_TRUE(warnings.empty()) << warnings.front();
  return m;
}

TEST(RobustnessBench, SmokeSuitesSchemaResumeAndDeterminism) {
  TempDir dir("rbench");
  dir.Write("push_short.yaml",
            "name: push_short\nduration_s: 1.5\nterrain: flat\nfriction: 0.8\n"
            "pushes:\n  - {force_n: [0, 10, 0], point: trunk, start_s: 0.5, duration_s: 0.1}\n"
            "initial: {pose: standing}\n");
  const std::string plain =
      dir.Write("smoke_plain.yaml",
                "name: smoke_plain\ndescription: stand 1.5 s\n"
                "scenario: ${config_dir}/scenarios/flat.yaml\n"
                "teleop: ${config_dir}/teleop/stand.yaml\nduration_s: 1.5\n"
                "controllers: [decomposition]\n"
                "pass:\n  - {key: fell, equals: false}\n  - {key: distance_m, max: 0.5}\n");
  const std::string push =
      dir.Write("smoke_push.yaml",
                "name: smoke_push\ndescription: a push during the stand-up\n"
                "scenario: ${suite_dir}/push_short.yaml\n"
                "teleop: ${config_dir}/teleop/stand.yaml\nduration_s: 1.5\n"
                "pass:\n  - {key: fell, equals: false}\n"
                "bisect:\n  parameter: pushes[0].force_n[1]\n"
                "  report_as: {name: impulse_Ns, scale: 0.1}\n"
                "  low: 0\n  high: 4000\n  resolution: 1000\n  check_low: false\n  verify_below: 0\n");
  const std::string a = dir.path() + "/a", b = dir.path() + "/b";
  const std::string suites = " " + plain + " " + push;

  const CommandResult run = BenchUntilComplete(suites + " --jobs 2 --out " + a);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("| `smoke_plain` | pass | **PASS**"), std::string::npos) << run.output;
  const auto trials = ByTrial(a);
  ASSERT_EQ(trials.size(), 3u) << ReadFile(a + "/trials.jsonl");
  ASSERT_TRUE(trials.count("smoke_plain/run") && trials.count("smoke_push/b00") &&
              trials.count("smoke_push/b01"));
  const std::string lines = ReadFile(a + "/trials.jsonl");
  for (const char* key :
       {"\"suite\":", "\"controller\":\"decomposition\"", "\"trial\":", "\"parameter\":", "\"value\":",
        "\"reported_value\":", "\"pass\":", "\"failed_key\":", "\"failed_value\":", "\"failed_reason\":",
        "\"run_dir\":", "\"final_state_hash\":", "\"fingerprint\":"})
    EXPECT_NE(lines.find(key), std::string::npos) << key << "\n" << lines;
  const Trial& first = trials.at("smoke_push/b00");
  const Trial& second = trials.at("smoke_push/b01");
  EXPECT_EQ(first.value, 2000.0);
  EXPECT_EQ(first.reported_value, 200.0);
  EXPECT_EQ(second.value, first.pass ? 3000.0 : 1000.0) << "the second value follows from the first result";
  for (const auto& [id, t] : trials) {
    EXPECT_TRUE(fs::exists(a + "/" + t.run_dir + "/summary.json")) << id;
    EXPECT_TRUE(fs::exists(a + "/" + t.run_dir + "/series.csv")) << id;
    if (!t.pass) {  // braces: gtest's EXPECT_* expand to an if/else (-Wdangling-else)
      EXPECT_FALSE(t.failed_reason.empty()) << id;
      EXPECT_EQ(t.failed_key, "fell") << id;
    }
  }
  // The trial's scenario is the suite's with the parameter set.
  EXPECT_NE(ReadFile(a + "/" + first.run_dir + "/scenario.yaml").find("2000"), std::string::npos);
  const std::string summary = ReadFile(a + "/summary.json");
  for (const char* key : {"\"bench\":\"robustness\"", "\"name\":\"smoke_push\"", "\"kind\":\"bisect\"",
                          "\"largest_pass_impulse_Ns\":", "\"bracket\":[", "\"all_plain_suites_passed\":true",
                          "\"complete\":true"})
    EXPECT_NE(summary.find(key), std::string::npos) << key << "\n" << summary;
  EXPECT_NE(ReadFile(a + "/report.md").find("| `smoke_push` | largest impulse_Ns"), std::string::npos);

  // Resume runs nothing; without --resume the folder is refused; --json prints the summary on stdout.
  const CommandResult again = Shell(Bench() + suites + " --out " + a + " --resume --json 2>/dev/null");
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(again.output.rfind("{\"bench\":\"robustness\"", 0), 0u) << again.output;
  EXPECT_EQ(ReadFile(a + "/trials.jsonl"), lines) << "nothing new ran";
  // The world is part of every result: the default is the realistic one, and the same folder under another
  // world (or preset) reuses nothing.
  EXPECT_NE(summary.find("\"world\":\"realistic\""), std::string::npos) << summary;
  const CommandResult same = Shell(Bench() + suites + " --out " + a + " --dry-run 2>/dev/null");
  EXPECT_EQ(same.output, "smoke_plain decomposition complete\nsmoke_push decomposition complete\n")
      << same.output;
  const CommandResult other_world =
      Shell(Bench() + suites + " --out " + a + " --dry-run --world-set compute.mode=none 2>/dev/null");
  EXPECT_EQ(other_world.output, "smoke_plain decomposition run\nsmoke_push decomposition b00 value 2000\n")
      << other_world.output;
  const CommandResult bad_world = Shell(Bench() + suites + " --out " + a + " --dry-run --world moon 2>&1");
  EXPECT_EQ(bad_world.exit_code, 2) << bad_world.output;
  EXPECT_NE(bad_world.output.find("moon"), std::string::npos) << bad_world.output;
  const CommandResult refused = Shell(Bench() + suites + " --out " + a + " 2>&1");
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("--resume"), std::string::npos) << refused.output;

  // Determinism: the same suites elsewhere give the same values, verdicts and final states.
  const CommandResult other = BenchUntilComplete(suites + " --jobs 2 --out " + b);
  ASSERT_EQ(other.exit_code, 0) << other.output;
  const auto trials_b = ByTrial(b);
  ASSERT_EQ(trials_b.size(), trials.size());
  for (const auto& [id, t] : trials) {
    const Trial& u = trials_b.at(id);
    if (t.bisect) {
      EXPECT_EQ(u.value, t.value) << id;  // a plain run has no value (NaN)
    }
    EXPECT_EQ(u.pass, t.pass) << id;
    EXPECT_EQ(u.final_state_hash, t.final_state_hash) << id;
    EXPECT_EQ(u.distance_m, t.distance_m) << id;
  }

  // A broken suite: exit 2, naming the file and the key, nothing run.
  const std::string broken = dir.Write("broken.yaml", ReadFile(push) + "speed: 3\n");
  const CommandResult bad = Shell(Bench() + " " + broken + " --out " + dir.path() + "/c 2>&1");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("broken.yaml"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("speed"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir.path() + "/c/trials.jsonl"));
}

}  // namespace
}  // namespace locomanip::tools::bench
