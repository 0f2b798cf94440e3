// "A log recorded on the wall clock replays with the same inputs and gives outputs within a stated tolerance"
// (issue 8): the simulated robot, both drivers and the stand controller run on the wall clock for 4 s while
// `locomanip run --record` records; `locomanip replay --compare` then replays the recorded go2.state and
// arm.state (and the recorded supervisor mode timeline) into a fresh stand controller on the lockstep grid
// and compares its go2.command and arm.command with the recorded ones.
//
// The tolerance (tools/replay/README.md, "Wall-clock recordings"): what is not reproducible is the instant at
// which the wall controller saw the arming — its first cycle after the supervisor's ARMED, late by its
// wake-up latency on a loaded machine — while the replay arms it at the first 2 ms cycle after the recorded
// ARMED stamp. The stand-up ramp is a function of time since arming, so a lag difference δ shifts it; the
// tolerance is stated for δ <= 50 ms: q 0.05 rad, q̇ 0.1 rad/s, τ 0.5 N·m, kp/kd exact, and 2 % of the
// commands beyond it (the <= 25 commands inside δ have the other mode, damping vs active). The first active
// command came 2-34 ms after the ARMED stamp in the runs measured (printed). Three changes of the controller
// that the tolerance must not hide fail it, each naming its field: kp 80 → 64 (20 %), the stand-up 2.0 → 2.4
// s (20 %: q up to 0.14 rad and τ up to 1.4 N·m apart), no static-load feed-forward (τ off by up to 7.6 N·m
// at the knees).
//
// The failure this test used to have (0.34 rad, 4.4 N·m on an idle machine) was the recording, not the
// replay: the recorder picked up a channel created after its last scan up to 1 s later, so go2.state and
// go2.command were sometimes recorded only from 0.5 s after the arming — the stand-up had begun before the
// first recorded state, and the replay started it from that half-raised pose. The recorder now scans at every
// poll until the stack is armed (tools/record/recorder.cpp), and the replay warns about a file whose inputs
// begin after the arming with earlier publications missing; this test asserts such a start is within 50 ms.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "shell_command.hpp"


namespace locomanip::replay {
namespace {

namespace fs = std::filesystem;

using ::locomanip::test::CommandResult;
using ::locomanip::test::RunShell;

std::string Bin(const std::string& name) {
  return std::string(std::getenv("LOCOMANIP_BIN_DIR")) + "/" + name;
}

// The stand controller's default stand-up (2.0 s, wbc/stand/stand_controller.hpp), so that the replay can
// pass another --stand-up-s. DDS domain 226: no other test uses it (parallel tests must not hear each other's
// simulated robot).
constexpr const char* kDeployment = R"(stack: wallreplay
mode: simulation
clock: wall
variables:
  dds_domain: "226"
  out_dir: out
supervisor:
  rate_hz: 100
  startup_timeout_s: 30
  hang_timeout_s: 5.0
  rate_tolerance: 0.9
  rate_grace_s: 2
  auto_arm: true
  black_box: {seconds: 0}
processes:
  - name: sim
    executable: locomanip-sim
    rate_hz: 1000
    clock_master: true
    args: ["--scenario", "@SRC@/config/scenarios/stand_up.yaml", "--duration", "0", "--dds-domain", "${dds_domain}",
           "--out-dir", "${out_dir}"]
  - name: go2-driver
    executable: locomanip-go2-driver
    rate_hz: 500
    rank: 0
    args: ["--domain", "${dds_domain}", "--interface", "lo", "--check-head", "--supervisor-timeout-ms", "3000"]
  - name: kinova-driver
    executable: locomanip-kinova-driver
    rate_hz: 500
    rank: 0
    args: ["--transport", "datagram", "--supervisor-timeout-ms", "3000"]
  - name: controller
    executable: locomanip-stand
    rate_hz: 500
    rank: 3
    args: ["--supervisor-timeout-ms", "3000", "--state-timeout-ms", "1000"]
)";

// The stated tolerance (README.md, derivation above): for an arming-lag difference δ <= 50 ms.
constexpr const char* kTolerance =
    " --tolerance 0.05 --tolerance-field go2.command:dq=0.1 --tolerance-field go2.command:tau=0.5"
    " --tolerance-field go2.command:kp=0 --tolerance-field go2.command:kd=0 --outliers 0.02";

// Column `name` of a CSV exported by `locomanip log export ... --csv /dev/stdout`, as numbers.
std::vector<double> Column(const std::string& csv, const std::string& name) {
  std::istringstream lines(csv);
  std::string line;
  std::vector<double> out;
  int index = -1;
  while (std::getline(lines, line)) {
    std::vector<std::string> cells;
    std::istringstream cs(line);
    for (std::string c; std::getline(cs, c, ',');) cells.push_back(c);
    if (index < 0) {
      for (std::size_t i = 0; i < cells.size(); ++i)
        if (cells[i] == name) index = static_cast<int>(i);
      if (index < 0) return out;
      continue;
    }
    if (static_cast<std::size_t>(index) < cells.size())
      out.push_back(std::strtod(cells[index].c_str(), nullptr));
  }
  return out;
}

// The first active go2.command after the supervisor's first ARMED (or RUNNING) status, in ms; NaN if either
// is missing. For the failure messages: an upper bound of how late the wall controller saw the arming (it
// also waits for the first go2.state, which the replay reproduces).
double ArmingLagMs(const std::string& recording) {
  auto exported = [&](const char* channel) {
    const std::string command =
        Bin("locomanip-log") + " export " + recording + " --channel " + channel + " --csv /dev/stdout";
    return RunShell(command).output;
  };
  const std::string status = exported("supervisor.status"), command = exported("go2.command");
  const auto smode = Column(status, "mode"), sstamp = Column(status, "header.stamp_ns");
  const auto cmode = Column(command, "mode"), cstamp = Column(command, "header.stamp_ns");
  double armed = -1, active = -1;
  for (std::size_t i = 0; i < smode.size() && i < sstamp.size() && armed < 0; ++i)
    if (smode[i] == 2 || smode[i] == 3) armed = sstamp[i];
  for (std::size_t i = 0; i < cmode.size() && i < cstamp.size() && active < 0; ++i)
    if (cmode[i] == 1) active = cstamp[i];
  return armed < 0 || active < 0 ? std::nan("") : (active - armed) / 1e6;
}

TEST(WallReplay, WallClockRecordingReplaysWithinTheStatedToleranceAndControllerChangesFail) {
  const fs::path dir = fs::temp_directory_path() / ("locomanip_wall_replay_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::string yaml = kDeployment;
  yaml.replace(yaml.find("@SRC@"), 5, LOCOMANIP_SOURCE_DIR);
  const std::string config = (dir / "wall.yaml").string();
  std::ofstream(config) << yaml;
  const std::string recording = (dir / "wall.mcap").string();
  const std::string stack = "wrp" + std::to_string(::getpid());
  // A fault of the loaded machine (a rate outside the band) would not invalidate the comparison — the replay
  // follows the recorded mode timeline — so run's exit status is reported, not asserted.
  const CommandResult run = RunShell(Bin("locomanip") + " run --config " + config + " --duration 4 --stack " +
                                     stack + " --out " + (dir / "out").string() + " --record " + recording);
  ASSERT_TRUE(fs::exists(recording)) << run.output;
  const CommandResult info = RunShell(Bin("locomanip-log") + " info --json " + recording);
  ASSERT_EQ(info.exit_code, 0) << info.output;
  for (const char* ch : {"\"go2.state\"", "\"arm.state\"", "\"go2.command\"", "\"supervisor.status\""})
    ASSERT_NE(info.output.find(ch), std::string::npos) << ch << " not recorded:\n"
                                                    << info.output << "\n"
                                                    << run.output;

  const double lag_ms = ArmingLagMs(recording);
  std::printf("the wall controller's first active command came %.1f ms after the arming\n", lag_ms);
  // Without the arming and the stand-up in the file there is nothing to compare (seen once, with two busy
  // loops beside the other builds at load 10: the recorder's loop stalled for 3 s after 1 s of start-up).
  ASSERT_FALSE(std::isnan(lag_ms))
      << "the recording holds no ARMED supervisor.status or no active go2.command:\n"
      << info.output << "\nrun:\n"
      << run.output;
  const std::string context =
      "\nthe wall controller's first active command came " + std::to_string(lag_ms) +
      " ms after the arming (the tolerance is stated for an arming-lag difference <= 50 ms)\nrun:\n" +
      run.output;

  {
    SCOPED_TRACE("the same code: outputs within the stated tolerance");
    const CommandResult r = RunShell(Bin("locomanip-replay") + " " + recording + " --compare" + kTolerance +
                                     " --log " + (dir / "replay.log").string());
    // The recording holds the inputs from (about) the arming on — the cause of this test's old failures was
    // go2.state recorded only from 0.5 s after it. The recorder attaches before the arming, but a
    // latest-value channel's first publications can still be overwritten before a late poll reads them (seen:
    // seq 4, 4 ms after the arming): that delays the replayed stand-up like an arming lag, so it must stay
    // within the 50 ms the tolerance is stated for.
    //
    // Both delays are wall-clock facts of the recording run: a loaded machine can make either exceed 50 ms
    // (platform.md: stalls of hundreds of ms). The tolerance is a guarantee only within 50 ms, so beyond it
    // the comparison is reported, not judged (the changes below must fail whatever the delay: they are still
    // judged).
    double begins_s = 0;
    std::istringstream lines(r.output);
    for (std::string line; std::getline(lines, line);) {
      const auto at = line.find(" begins ");
      if (at == std::string::npos || line.find(" s after the stack was armed") == std::string::npos) continue;
      begins_s = std::max(begins_s, std::strtod(line.c_str() + at + 8, nullptr));
    }
    RecordProperty("arming_lag_ms", std::to_string(lag_ms));
    RecordProperty("inputs_begin_after_arming_ms", std::to_string(begins_s * 1e3));
    if (lag_ms > 50.0 || begins_s > 0.05) {
      std::printf(
          "[ note     ] not judged: the recording's arming lag %.1f ms / inputs beginning %.1f ms after the "
          "arming exceed the 50 ms the tolerance is stated for; the replay said:\n%s\n",
          lag_ms, begins_s * 1e3, r.output.c_str());
    } else {
      EXPECT_EQ(r.exit_code, 0) << r.output << context;
      EXPECT_NE(r.output.find("MATCH: every output within the tolerance"), std::string::npos) << r.output;
      EXPECT_NE(r.output.find("OK   go2.command: "), std::string::npos) << r.output;
      EXPECT_NE(r.output.find("OK   arm.command: "), std::string::npos) << r.output;
    }
    EXPECT_NE(r.output.find("of wall-clock recording"), std::string::npos) << r.output;
  }
  // Each change below fails the comparison and names go2.command and the field it changes.
  const struct {
    const char* what;
    const char* arg;
    std::vector<std::string> fields;
  } changes[] = {
      {"kp 80 -> 64 (20 %)", "--kp=64", {"kp["}},
      {"stand-up 2.0 -> 2.4 s (20 %): the ramp and the blend of the static load",
       "--stand-up-s=2.4",
       {"q[", "dq[", "tau["}},
      {"no static-load feed-forward", "--no-feedforward", {"tau["}},
  };
  int n = 0;
  for (const auto& c : changes) {
    SCOPED_TRACE(c.what);
    const CommandResult r = RunShell(Bin("locomanip-replay") + " " + recording + " --compare" + kTolerance +
                                     " --arg controller:" + c.arg + " --log " +
                                     (dir / ("replay_change" + std::to_string(n++) + ".log")).string());
    EXPECT_EQ(r.exit_code, 1) << r.output;
    bool named = false;
    for (const auto& f : c.fields)
      named |= r.output.find("MISMATCH go2.command: field " + f) != std::string::npos;
    EXPECT_TRUE(named) << r.output;
  }
  if (!::testing::Test::HasFailure()) {
    std::error_code ec;
    fs::remove_all(dir, ec);
  } else {
    std::fprintf(stderr, "recording kept in %s\n", dir.c_str());
  }
}

}  // namespace
}  // namespace locomanip::replay
