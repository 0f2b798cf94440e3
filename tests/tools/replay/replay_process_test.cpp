// Hardware-in-loop replay of the full simulated stack (tools/replay):
//   - `locomanip run --record` on the lockstep clock captures every publication of the inputs from time 0
//   (the
//     recorder is a rank-7 lockstep participant);
//   - the lockstep stack is bit-deterministic: a second identical run gives the same bytes on every channel
//   (the
//     determinism premise of the exact replay test, checked rather than assumed);
//   - replaying the recording with the same code reproduces estimate, nmpc.plan, go2.command and arm.command
//   bit for
//     bit, and a changed WBC gain (--arg controller:--kp=...) makes the comparison fail naming go2.command
//     and a field;
//   - truncated, corrupted and foreign files are refused with the reader's explanation (exit 2).
// The deployment is config/sim.yaml (LOCOMANIP_REPLAY_TEST_CONFIG overrides it), 3 simulated seconds of the
// default scenario: stand-up, standing, NMPC plans and WBC tracking. Each run has its own stack name and DDS
// domain is the deployment's (runs of this suite are sequential).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "record/json.hpp"
#include "shell_command.hpp"

namespace locomanip::replay {
namespace {

namespace fs = std::filesystem;

using ::locomanip::test::CommandResult;
using ::locomanip::test::RunShell;

std::string Bin(const std::string& name) {
  return std::string(std::getenv("LOCOMANIP_BIN_DIR")) + "/" + name;
}

std::string Config() {
  const char* c = std::getenv("LOCOMANIP_REPLAY_TEST_CONFIG");
  return c ? c : std::string(LOCOMANIP_SOURCE_DIR) + "/config/sim.yaml";
}

// The known way a lockstep run stops being deterministic: the WBC's arming gate reads supervisor.status on
// the wall clock, so a supervisor stalled beyond the gate's bound by a loaded machine disarms it for a moment
// ("waiting" in its log after time 0). Returns the instants of such entries in a recording, for the failure
// messages.
std::string GateGlitches(const std::string& recording) {
  const CommandResult r =
      RunShell(Bin("locomanip-log") + " export " + recording + " --channel log.controller --csv /dev/stdout");
  std::string found;
  std::istringstream lines(r.output);
  for (std::string line; std::getline(lines, line);) {
    if (line.find(",waiting") == std::string::npos) continue;
    const std::string t = line.substr(0, line.find(','));
    if (t != "0") found += " t=" + t + "ns";
  }
  return found.empty()
             ? std::string()
             : "\nNOTE: in " + recording + " the WBC lost its arming gate at" + found +
                   " (supervisor.status older than the gate's wall-clock bound on a loaded machine): that "
                   "recorded run was perturbed, see tools/replay/README.md, Determinism";
}

// One test (ctest runs each gtest case in its own process, and the recordings are the expensive part): two
// recordings, two replays, four damaged files. About 1 min on an idle 2-core machine.
TEST(Replay, RecordReplayCompareEndToEnd) {
  const fs::path dir = fs::temp_directory_path() / ("locomanip_replay_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto recording = [&](const char* n) { return (dir / (std::string(n) + ".mcap")).string(); };
  for (const char* n : {"a", "b"}) {
    const std::string stack = std::string("rpt") + n + std::to_string(::getpid());
    const CommandResult r =
        RunShell(Bin("locomanip") + " run --config " + Config() + " --clock lockstep --duration 3 --stack " +
                 stack + " --out " + (dir / n).string() + " --record " + recording(n));
    ASSERT_EQ(r.exit_code, 0) << "locomanip run (" << n << "):\n" << r.output;
    ASSERT_TRUE(fs::exists(recording(n)));
  }

  {
    SCOPED_TRACE("the lockstep recording has every input and output from time 0 to the end");
    const CommandResult r = RunShell(Bin("locomanip-log") + " info --json " + recording("a"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    // 3 s at 500 Hz from t = 0 to t = 3 s inclusive: 1501 messages, seq 1..1501, nothing skipped.
    for (const char* ch : {"go2.state", "arm.state", "go2.command", "arm.command", "estimate"}) {
      const auto at = r.output.find(std::string("\"") + ch + "\"");
      ASSERT_NE(at, std::string::npos) << ch << " not recorded:\n" << r.output;
      const std::string entry = r.output.substr(at, r.output.find('}', at) - at);
      EXPECT_NE(entry.find("\"messages\":1501"), std::string::npos) << entry;
      EXPECT_NE(entry.find("\"first_seq\":1,"), std::string::npos) << entry;
    }
  }
  {
    SCOPED_TRACE(
        "log info gives the span per time base: simulated time for the stack, CLOCK_MONOTONIC for the "
        "supervisor's own channels (one span over both mixed uptime with simulated seconds)");
    const CommandResult r = RunShell(Bin("locomanip-log") + " info " + recording("a"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    // The stack's channels: from time 0 to the end of the 3 s run (the simulator's last step may lie 1 ms
    // beyond).
    const auto sim = r.output.find("span      ");
    ASSERT_NE(sim, std::string::npos) << r.output;
    const std::string sim_line = r.output.substr(sim, r.output.find('\n', sim) - sim);
    const double sim_span = std::strtod(sim_line.c_str() + 10, nullptr);
    EXPECT_GE(sim_span, 3.0) << sim_line;
    EXPECT_LE(sim_span, 3.0015) << sim_line;
    EXPECT_NE(sim_line.find(" s of simulated time from 0.000 s to "), std::string::npos) << sim_line;
    // The supervisor's channels, apart.
    const auto mono = r.output.find(" of CLOCK_MONOTONIC from ");
    ASSERT_NE(mono, std::string::npos) << r.output;
    const std::string mono_line = r.output.substr(mono, r.output.find('\n', mono) - mono);
    EXPECT_NE(mono_line.find("supervisor.status"), std::string::npos) << mono_line;
    EXPECT_EQ(mono_line.find("go2.state"), std::string::npos) << mono_line;
    // --json: the top-level span is the first time base's (the stack's simulated time).
    const CommandResult j = RunShell(Bin("locomanip-log") + " info --json " + recording("a"));
    record::Json info;
    std::string error;
    ASSERT_TRUE(record::ParseJson(j.output, &info, &error)) << error << "\n" << j.output;
    ASSERT_TRUE(info.contains("duration_s")) << j.output;
    EXPECT_NEAR(info.at("duration_s").get<double>(), sim_span, 0.0005)
        << j.output;  // the text has 3 decimals
    EXPECT_EQ(info.at("start_ns"), 0) << j.output;
    ASSERT_TRUE(info.contains("time_bases")) << j.output;
    const record::Json& bases = info.at("time_bases");
    ASSERT_EQ(bases.size(), 2u) << j.output;
    EXPECT_EQ(bases.at(0).at("clock"), "simulated") << j.output;
    EXPECT_EQ(bases.at(1).at("clock"), "monotonic") << j.output;
  }
  {
    SCOPED_TRACE("two lockstep runs of the same deployment are bit-identical (the determinism premise)");
    const CommandResult r =
        RunShell(Bin("locomanip-replay") + " " + recording("a") + " --diff " + recording("b"));
    EXPECT_EQ(r.exit_code, 0) << r.output << GateGlitches(recording("a")) << GateGlitches(recording("b"));
    EXPECT_NE(r.output.find("MATCH: every common channel within bit-identity"), std::string::npos)
        << r.output;
  }
  {
    SCOPED_TRACE("replaying with the same code reproduces the controllers' outputs bit for bit");
    const CommandResult r = RunShell(Bin("locomanip-replay") + " " + recording("a") + " --compare --log " +
                                     (dir / "replay.log").string());
    EXPECT_EQ(r.exit_code, 0) << r.output << GateGlitches(recording("a"));
    EXPECT_NE(r.output.find("MATCH: every output within bit-identity"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("not started: sim, go2-driver, kinova-driver, teleop"), std::string::npos)
        << r.output;
    for (const char* ch : {"estimate", "nmpc.plan", "go2.command", "arm.command"})
      EXPECT_NE(r.output.find(std::string("OK   ") + ch + ": identical"), std::string::npos) << ch << "\n"
                                                                                             << r.output;
  }
  {
    SCOPED_TRACE("a changed WBC gain fails the comparison, naming the channel and the field");
    const CommandResult r =
        RunShell(Bin("locomanip-replay") + " " + recording("a") +
                 " --compare --arg controller:--kp=300 --log " + (dir / "replay_kp.log").string());
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("MISMATCH go2.command: field "), std::string::npos) << r.output;
    // The estimator and the NMPC do not see the WBC's gain (open loop): still identical.
    EXPECT_NE(r.output.find("OK   estimate: identical"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("OK   nmpc.plan: identical"), std::string::npos) << r.output;
  }
  {
    SCOPED_TRACE("truncated, corrupted, foreign and missing files are refused with the reason");
    const std::string src = recording("a");
    const auto size = fs::file_size(src);
    const std::string cut = (dir / "truncated.mcap").string();  // a recorder killed mid-run
    fs::copy_file(src, cut, fs::copy_options::overwrite_existing);
    fs::resize_file(cut, size * 2 / 3);
    CommandResult r = RunShell(Bin("locomanip-replay") + " " + cut + " --compare");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("cannot replay"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("damaged"), std::string::npos) << r.output;
    const std::string bad = (dir / "corrupted.mcap").string();  // bytes overwritten inside a chunk
    fs::copy_file(src, bad, fs::copy_options::overwrite_existing);
    {
      std::fstream f(bad, std::ios::in | std::ios::out | std::ios::binary);
      f.seekp(static_cast<std::streamoff>(size / 2));
      const std::string junk(16, 'x');
      f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
    }
    r = RunShell(Bin("locomanip-replay") + " " + bad + " --compare");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("damaged"), std::string::npos) << r.output;
    const std::string foreign = (dir / "foreign.mcap").string();
    std::ofstream(foreign) << "this is not a recording\n";
    r = RunShell(Bin("locomanip-replay") + " " + foreign);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("not an MCAP file"), std::string::npos) << r.output;
    r = RunShell(Bin("locomanip-replay") + " " + (dir / "missing.mcap").string());
    EXPECT_EQ(r.exit_code, 2) << r.output;
  }
  if (!::testing::Test::HasFailure()) {
    std::error_code ec;
    fs::remove_all(dir, ec);
  } else {
    std::fprintf(stderr, "recordings kept in %s\n", dir.c_str());
  }
}

}  // namespace
}  // namespace locomanip::replay
