// The run side of `locomanip bench robustness` without a stack (tools/bench/robustness_campaign.hpp): each
// task's next trial from the results so far, and the job source through the shared job loop on a stand-in
// `locomanip` that writes a run summary, where a bisection's trials follow one another (its second value
// follows the first result) and every trial is one line of trials.jsonl.
#include "tools/bench/robustness_campaign.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace locomanip::tools::bench {
namespace {

namespace fs = std::filesystem;

struct TempFolder {
  std::string path =
      (fs::temp_directory_path() / ("robustness_campaign_" + std::to_string(::getpid()))).string();
  TempFolder() { ResetDirectory(path); }
  ~TempFolder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string ConfigDir() {
  return std::string(std::getenv("LOCOMANIP_SOURCE_DIR")) + "/config";
}

Suite LoadText(const std::string& dir, const std::string& name, const std::string& body) {
  const std::string file = dir + "/" + name + ".yaml";
  std::ofstream(file) << "name: " << name << "\ndescription: a probe\n"
                      << "scenario: ${config_dir}/scenarios/push_trunk.yaml\n"
                      << "teleop: ${config_dir}/teleop/stand.yaml\nduration_s: 2\n"
                      << "controllers: [decomposition]\npass:\n  - {key: fell, equals: false}\n"
                      << body;
  return LoadSuite(file, ConfigDir());
}

const char* kBisect =
    "bisect:\n"
    "  parameter: pushes[0].force_n[1]\n"
    "  report_as: {name: impulse_Ns, scale: 0.1}\n"
    "  low: 0\n"
    "  high: 400\n"
    "  resolution: 200\n";

TEST(RobustnessCampaign, APlainSuiteHasOneTrialAndABisectionStartsAtLow) {
  TempFolder dir;
  const Suite plain = LoadText(dir.path, "plain", "");
  const auto first = NextTrialOf(plain, "decomposition", {});
  ASSERT_TRUE(first);
  EXPECT_EQ(first->id, "run");
  EXPECT_TRUE(std::isnan(first->value));
  Trial done;
  done.suite = plain.name;
  done.controller = "decomposition";
  done.trial = "run";
  done.fingerprint = plain.fingerprint;
  EXPECT_FALSE(NextTrialOf(plain, "decomposition", {done})) << "one result completes a plain suite";
  const Suite search = LoadText(dir.path, "search", kBisect);
  const auto b0 = NextTrialOf(search, "decomposition", {});
  ASSERT_TRUE(b0);
  EXPECT_EQ(b0->id, "b00");
  EXPECT_EQ(b0->value, 0.0);
  EXPECT_EQ(FormatValue(b0->value), "0");
  EXPECT_EQ(FormatValue(0.1 + 0.2), "0.3");
}

// The jobs on a stand-in `locomanip run` that passes while the push is below 150 N (it reads the value from
// the trial's scenario file) and writes the summary keys the judge needs.
TEST(RobustnessCampaign, TheJobsRunABisectionTrialAfterTrialAndAppendEachLine) {
  TempFolder dir;
  const std::string fake = dir.path + "/locomanip";
  std::ofstream(fake)
      << "#!/bin/sh\n"
         "while [ \"$1\" != --out ]; do\n"
         "  [ \"$1\" = --scenario ] && scenario=$2\n"
         "  shift\n"
         "done\n"
         "out=$2; fell=false\n"
         "grep -q 'with pushes\\[0\\].force_n\\[1\\] = \\(2\\|3\\|4\\)' \"$scenario\" && fell=true\n"
         "printf '{\"distance_m\":0.1,\"fell\":%s,\"sim_time_s\":2,\"ran_s\":2}' $fell "
         "> \"$out/summary.json\"\n";
  fs::permissions(fake, fs::perms::owner_all);
  RobustnessCampaign c;
  c.suites = {LoadText(dir.path, "search", kBisect), LoadText(dir.path, "plain", "")};
  c.controllers = {"decomposition"};
  c.tasks = {Task{0, "decomposition"}, Task{1, "decomposition"}};
  c.out_abs = dir.path;
  c.locomanip_path = fake;
  c.config_path = ConfigDir() + "/sim.yaml";
  c.world_file = ConfigDir() + "/worlds/ideal.yaml";
  c.stack_prefix = "ctest_rc" + std::to_string(::getpid()) + "t";
  std::vector<Trial> results;
  RobustnessJobs jobs(c, results, "test");
  JobLoopOptions loop;
  loop.jobs = 2;
  loop.lock_dir = dir.path;
  loop.domain_first = 10;
  loop.domain_last = 20;
  loop.poll_s = 0.02;
  loop.stop_requested = [] { return false; };
  ProgressPrinter progress;
  const JobLoopResult r = RunJobs(jobs, loop, progress);
  EXPECT_EQ(r.errors, 0u);
  // Low (0) passes, so the search goes on to the midpoint 200, which fails: 200 − 0 ≤ the resolution, done
  // after two trials (a failing low would have ended it after one).
  std::vector<std::string> warnings;
  const std::vector<Trial> lines = ReadTrials(c.trials_path(), &warnings);
  EXPECT_EQ(lines.size(), results.size());
  std::vector<std::string> search;
  for (const Trial& t : lines)
    if (t.suite == "search")
      search.push_back(t.trial + "=" + FormatValue(t.value) + (t.pass ? " pass" : " fail"));
  EXPECT_EQ(search, (std::vector<std::string>{"b00=0 pass", "b01=200 fail"}));
  EXPECT_EQ(r.good + r.bad, lines.size());
  EXPECT_TRUE(fs::exists(dir.path + "/search/decomposition/b01_v200/scenario.yaml"));
  for (const Task& t : c.tasks) EXPECT_FALSE(t.errored) << t.error;
  const std::string command = ReadFile(dir.path + "/plain/decomposition/run/command.txt");
  EXPECT_NE(command.find(" --controller decomposition "), std::string::npos) << command;
  EXPECT_NE(command.find(" --var dds_domain=1"), std::string::npos) << command;
}

}  // namespace
}  // namespace locomanip::tools::bench
