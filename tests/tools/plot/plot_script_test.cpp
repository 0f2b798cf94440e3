// Claims about `locomanip-plot` (tools/plot/plot_run.py) on small synthetic series:
//   - from a run directory (series.csv + sim_summary.json) it writes velocity.png and trajectory.png, real
//   PNGs,
//     whose title (also PNG text metadata) names the scenario and the mean tracking error from the summary;
//   - without a summary the error comes from the series itself, and a series without command says so;
//   - a missing, empty or malformed CSV exits 2 with a message naming the file, the line and the problem;
//   - without matplotlib it exits 3 with a one-line message (--check too).
#include <gtest/gtest.h>

#include <cstring>

#include "plot_test_support.hpp"

namespace locomanip::plot {
namespace {

using test::IsPng;
using test::ReadFile;
using test::RunShell;
using test::TempDir;

const char* kHeader =
    "t,cmd_vx,cmd_vy,cmd_yaw_rate,cmd_fresh,vx,vy,yaw_rate,x,y,z,roll,pitch,yaw,nmpc_plans,nmpc_valid_"
    "fraction,"
    "nmpc_solve_ms\n";

// 2 s at 50 Hz: no command for 0.5 s, then vx 0.4 commanded, achieved 0.3 (error 0.1 m/s), yaw rate 0.2 /
// 0.15.
std::string SyntheticSeries(bool with_command = true) {
  std::string text = kHeader;
  double x = 0;
  for (int i = 0; i <= 100; ++i) {
    const double t = 0.02 * i;
    const bool on = with_command && t >= 0.5;
    const double vx = on ? 0.3 : 0.0;
    x += vx * 0.02;
    char line[256];
    std::snprintf(line, sizeof(line), "%g,%g,0,%g,%d,%g,0,%g,%g,0,0.3,0.01,-0.02,0,%d,%s,%s\n", t,
                  on ? 0.4 : 0.0, on ? 0.2 : 0.0, on ? 1 : 0, vx, on ? 0.15 : 0.0, x, i / 3,
                  i < 3 ? "nan" : "0.9", i < 3 ? "nan" : "12.5");
    text += line;
  }
  return text;
}

TEST(PlotScript, WritesBothPngsWithTheScenarioAndTheMeanTrackingErrorInTheTitle) {
  if (!test::MatplotlibUsable()) GTEST_SKIP() << "matplotlib not available to locomanip-plot";
  TempDir dir("plot_ok");
  dir.Write("series.csv", SyntheticSeries());
  dir.Write("sim_summary.json",
            "{\n  \"scenario\": \"synthetic_walk\",\n  \"track_v_err_mean_mps\": 0.1234,\n"
            "  \"track_yaw_rate_err_mean_radps\": 0.0456\n}\n");
  const auto r = RunShell(test::Plot() + " " + dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* name : {"velocity.png", "trajectory.png"}) {
    const std::string png = dir.path() + "/" + name;
    EXPECT_TRUE(IsPng(png));
    EXPECT_NE(r.output.find(png), std::string::npos) << r.output;
  }
  const std::string velocity = ReadFile(dir.path() + "/velocity.png");
  EXPECT_NE(velocity.find("synthetic_walk: commanded vs achieved base velocity"), std::string::npos);
  EXPECT_NE(velocity.find("mean tracking error |v| 0.123 m/s, yaw rate 0.046 rad/s"), std::string::npos);
  EXPECT_NE(ReadFile(dir.path() + "/trajectory.png").find("synthetic_walk: base trajectory"),
            std::string::npos);
}

// The simulator's columns since the arm tracking (Fig. 5): the original 17, arm_q_ref_0..3, arm_q_0..3,
// cart_x/y. Joint 2 lags its reference by 0.1 rad (5.73 deg) throughout, the others track exactly; no
// reference for 0.5 s.
std::string SeriesWithArm() {
  std::string text =
      std::string(kHeader, std::strlen(kHeader) - 1) +
      ",arm_q_ref_0,arm_q_ref_1,arm_q_ref_2,arm_q_ref_3,arm_q_0,arm_q_1,arm_q_2,arm_q_3,cart_x,cart_y\n";
  for (int i = 0; i <= 100; ++i) {
    const double t = 0.02 * i;
    const bool ref = t >= 0.5;
    const double q[4] = {0.1 * t, 3.8, 5.6 - 0.2 * t, 0.0};
    char line[512];
    std::snprintf(line, sizeof(line), "%g,0,0,0,%d,0,0,0,0,0,0.3,0,0,0,%d,0.9,3", t, ref ? 1 : 0, i / 3);
    text += line;
    for (int j = 0; j < 4; ++j) {
      std::snprintf(line, sizeof(line), ",%s", ref ? std::to_string(q[j]).c_str() : "nan");
      text += line;
    }
    for (int j = 0; j < 4; ++j) {
      std::snprintf(line, sizeof(line), ",%.9g", q[j] - (j == 1 ? 0.1 : 0.0));
      text += line;
    }
    text += ",nan,nan\n";
  }
  return text;
}

TEST(PlotScript, ArmTrackingPlotShowsReferenceAgainstActualWithTheRmsErrorPerJoint) {
  if (!test::MatplotlibUsable()) GTEST_SKIP() << "matplotlib not available to locomanip-plot";
  TempDir dir("plot_arm");
  dir.Write("series.csv", SeriesWithArm());
  const auto r = RunShell(test::Plot() + " " + dir.path() + " --scenario arm_scene");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string png = dir.path() + "/arm_tracking.png";
  EXPECT_TRUE(IsPng(png));
  EXPECT_NE(r.output.find(png), std::string::npos) << r.output;
  const std::string arm = ReadFile(png);
  EXPECT_NE(arm.find("arm_scene: arm joint tracking (Fig. 5 style)"), std::string::npos);
  // RMS over the rows with a reference only: 0.1 rad on joint 2, 0 elsewhere.
  EXPECT_NE(arm.find("RMS error per joint [deg] 1: 0.00, 2: 5.73, 3: 0.00, 4: 0.00"), std::string::npos);
}

TEST(PlotScript, AnOlderSeriesWithoutArmColumnsGetsNoArmPlotAndSaysSo) {
  if (!test::MatplotlibUsable()) GTEST_SKIP() << "matplotlib not available to locomanip-plot";
  TempDir dir("plot_noarm");
  dir.Write("series.csv", SyntheticSeries());
  const auto r = RunShell(test::Plot() + " " + dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/arm_tracking.png"));
  EXPECT_NE(r.output.find("no arm tracking plot"), std::string::npos) << r.output;
}

TEST(PlotScript, WithoutASummaryTheErrorComesFromTheSeriesAndOutGoesWhereAsked) {
  if (!test::MatplotlibUsable()) GTEST_SKIP() << "matplotlib not available to locomanip-plot";
  TempDir dir("plot_nosum");
  const std::string csv = dir.Write("run.csv", SyntheticSeries());
  const auto r = RunShell(test::Plot() + " " + csv + " --out " + dir.path() + "/pngs --scenario my_scene");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(IsPng(dir.path() + "/pngs/velocity.png"));
  EXPECT_TRUE(IsPng(dir.path() + "/pngs/trajectory.png"));
  // Rows with a command: |v| error 0.1 m/s, yaw rate 0.05 rad/s.
  const std::string velocity = ReadFile(dir.path() + "/pngs/velocity.png");
  EXPECT_NE(velocity.find("my_scene: commanded vs achieved"), std::string::npos);
  EXPECT_NE(velocity.find("mean tracking error |v| 0.100 m/s, yaw rate 0.050 rad/s"), std::string::npos);
}

TEST(PlotScript, ASeriesWithoutCommandSaysSo) {
  if (!test::MatplotlibUsable()) GTEST_SKIP() << "matplotlib not available to locomanip-plot";
  TempDir dir("plot_nocmd");
  dir.Write("series.csv", SyntheticSeries(/*with_command=*/false));
  const auto r = RunShell(test::Plot() + " " + dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(IsPng(dir.path() + "/velocity.png"));
  EXPECT_NE(ReadFile(dir.path() + "/velocity.png").find("no velocity command"), std::string::npos);
}

TEST(PlotScript, MissingOrMalformedInputExitsTwoWithAClearMessage) {
  if (!test::MatplotlibUsable()) GTEST_SKIP() << "matplotlib not available to locomanip-plot";
  TempDir dir("plot_bad");
  struct Case {
    std::string file, text, message;
  };
  const std::string good_row = "0,0,0,0,0,0,0,0,0,0,0.3,0,0,0,0,nan,nan\n";
  const Case cases[] = {
      {"empty.csv", "", "empty file"},
      {"header.csv", "t,cmd_vx,vx\n0,0,0\n", "line 1: header lacks column(s) cmd_vy, cmd_yaw_rate, vy"},
      {"cell.csv", std::string(kHeader) + good_row + "0.02,0,0,0,0,abc,0,0,0,0,0.3,0,0,0,0,nan,nan\n",
       "line 3: column 'vx': 'abc' is not a number"},
      {"fields.csv", std::string(kHeader) + good_row + "0.02,0,0\n", "line 3: 3 fields, the header has 17"},
      {"rows.csv", kHeader, "no data rows after the header"},
      {"time.csv", std::string(kHeader) + "1" + good_row.substr(1) + good_row,
       "column 't' must be finite and non-decreasing"},
  };
  for (const Case& c : cases) {
    const std::string path = dir.Write(c.file, c.text);
    const auto r = RunShell(test::Plot() + " " + path);
    EXPECT_EQ(r.exit_code, 2) << c.file << ": " << r.output;
    EXPECT_NE(r.output.find("locomanip plot: error: " + path + ": " + c.message), std::string::npos)
        << c.file << ": " << r.output;
    EXPECT_EQ(r.output.find("Traceback"), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir.path() + "/velocity.png")) << c.file;
  }
  const auto r = RunShell(test::Plot() + " " + dir.path() + "/nowhere");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(dir.path() + "/nowhere: no such file"), std::string::npos) << r.output;
  // A directory without series.csv names the file it looked for.
  const auto d = RunShell(test::Plot() + " " + dir.path());
  EXPECT_EQ(d.exit_code, 2) << d.output;
  EXPECT_NE(d.output.find(dir.path() + "/series.csv: no such file"), std::string::npos) << d.output;
}

TEST(PlotScript, WithoutMatplotlibExitsThreeWithOneLine) {
  TempDir dir("plot_nompl");
  dir.Write("series.csv", SyntheticSeries());
  const std::string env = "PYTHONPATH=" + test::NoMatplotlibPythonPath(dir) + " ";
  const auto check = RunShell(env + test::Plot() + " --check");
  EXPECT_EQ(check.exit_code, 3) << check.output;
  const auto r = RunShell(env + test::Plot() + " " + dir.path());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("locomanip plot: matplotlib is not available"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("python3-matplotlib"), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/velocity.png"));
}

}  // namespace
}  // namespace locomanip::plot
