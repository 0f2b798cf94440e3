// The evaluation output at the end of `locomanip run`, end to end on real processes: a deployment of only the
// simulator (the lockstep clock master) under the supervisor, run for 0.5 simulated seconds. Claims:
//   - the printed summary has the robot line, the tracking line (here: no reference → "zero command"), the NMPC line
//     (here: no plans) and the PNG paths; summary.json has the simulator's evaluation keys and the plot paths;
//   - `locomanip plot OUT` (git-style dispatch to locomanip-plot) re-plots the run;
//   - without matplotlib the run still succeeds, with one warning line instead of the plots.
#include <gtest/gtest.h>

#include <vector>

#include "ipc/segment.hpp"
#include "plot_test_support.hpp"

namespace locomanip::plot {
namespace {

using test::BinDir;
using test::IsPng;
using test::ReadFile;
using test::RunShell;
using test::TempDir;

class SimOnlyRun {
 public:
  SimOnlyRun(const std::string& tag, int domain) : dir_(tag), stack_(tag + std::to_string(::getpid())) {
    ipc::UnlinkStack(stack_);
    out_ = dir_.path() + "/out";
    config_ = dir_.Write("deploy.yaml", "stack: " + stack_ +
                                            "\nmode: simulation\nclock: lockstep\n"
                                            "supervisor: {startup_timeout_s: 30, auto_arm: true}\n"
                                            "processes:\n"
                                            "  - name: sim\n"
                                            "    executable: " +
                                            BinDir() +
                                            "/locomanip-sim\n"
                                            "    rate_hz: 1000\n"
                                            "    clock_master: true\n"
                                            "    args: [\"--duration\", \"0\", \"--dds-domain\", \"" +
                                            std::to_string(domain) + "\", \"--out-dir\", \"" + out_ + "\"]\n");
  }
  ~SimOnlyRun() { ipc::UnlinkStack(stack_); }
  test::CommandResult Run(const std::string& env = "") const {
    return test::RunShell(env + BinDir() + "/locomanip run --config " + config_ + " --duration 0.5 --out " + out_ +
                     " --summary-json " + out_ + "/s.json");
  }
  const std::string& out() const { return out_; }
  const TempDir& dir() const { return dir_; }

 private:
  TempDir dir_;
  std::string stack_, out_, config_;
};

TEST(RunPlots, RunPrintsTheEvaluationAndWritesThePlots) {
  if (!test::MatplotlibUsable()) GTEST_SKIP() << "matplotlib not available to locomanip-plot";
  SimOnlyRun run("rplot", 96);
  const auto r = run.Run();
  ASSERT_EQ(r.exit_code, 0) << r.output << ReadFile(run.out() + "/stack.log");
  const std::string out = run.out();
  EXPECT_NE(r.output.find("robot: distance "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("tracking: no velocity command (reference absent: zero command)"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("nmpc: no plans seen"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("plot: " + out + "/velocity.png"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("plot: " + out + "/trajectory.png"), std::string::npos) << r.output;
  EXPECT_TRUE(IsPng(out + "/velocity.png"));
  EXPECT_TRUE(IsPng(out + "/trajectory.png"));
  EXPECT_TRUE(IsPng(out + "/arm_tracking.png"));
  EXPECT_NE(r.output.find("plot: " + out + "/arm_tracking.png"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(out + "/series.csv"));
  const std::string json = ReadFile(out + "/s.json");
  for (const std::string& key : std::vector<std::string>{
           "\"distance_m\":", "\"fell\":", "\"command_active_s\":0,", "\"track_vx_err_mean_mps\":null,",
           "\"nmpc_plans\":0,", "\"nmpc_solve_ms_p50\":null,", "\"nmpc_solve_ms_p99\":null,",
           "\"series_rows\":26,",
           "\"plots\":[\"" + out + "/velocity.png\",\"" + out + "/trajectory.png\",\"" + out +
               "/arm_tracking.png\"]"})
    EXPECT_NE(json.find(key), std::string::npos) << key << " missing in " << json;
  EXPECT_EQ(ReadFile(out + "/summary.json"), ReadFile(out + "/s.json"));

  // Re-plot through the front command's dispatch.
  std::filesystem::remove(out + "/velocity.png");
  const auto p = RunShell(BinDir() + "/locomanip plot " + out);
  EXPECT_EQ(p.exit_code, 0) << p.output;
  EXPECT_TRUE(IsPng(out + "/velocity.png"));
}

TEST(RunPlots, WithoutMatplotlibTheRunSucceedsWithOneWarningLine) {
  SimOnlyRun run("rnompl", 97);
  const auto r = run.Run("PYTHONPATH=" + test::NoMatplotlibPythonPath(run.dir()) + " ");
  ASSERT_EQ(r.exit_code, 0) << r.output << ReadFile(run.out() + "/stack.log");
  EXPECT_NE(r.output.find("locomanip run: warning: no plots: python3 matplotlib is not available"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("plot: "), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(run.out() + "/velocity.png"));
  // The evaluation is printed all the same.
  EXPECT_NE(r.output.find("tracking: "), std::string::npos) << r.output;
  EXPECT_NE(ReadFile(run.out() + "/s.json").find("\"plots\":[]"), std::string::npos);
}

}  // namespace
}  // namespace locomanip::plot
