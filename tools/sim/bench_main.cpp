// locomanip-bench-sim (`locomanip bench sim`): how fast the simulator is and how long a command takes to come back.
//
//   physics   the full robot (legs held by a standing PD command through LegMotors, arm held by the actuator
//             emulator's default position hold) on the block terrain: wall time per physics step, steps/s and the
//             real-time factor steps/s ÷ (1/dt)
//   rtt       a driver-like peer in this process and a real locomanip-sim child (wall clock, 1 kHz) on loopback DDS:
//             at 500 Hz send a LowCmd, wait for the first LowState whose `reserve` echoes that command's CRC
//             (dds_bridge.hpp). That is DDS delivery both ways plus the wait for the simulator's next step (≤ 1 ms).
// Prints median / p99 / max; --json for one JSON object. Statistics only: nothing is asserted.
#include <CLI/CLI.hpp>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "daemon/runtime/clock.hpp"
#include "drivers/go2/dds_link.hpp"
#include "locomanip/model/description.hpp"
#include "record/json.hpp"
#include "tools/sim/leg_motors.hpp"
#include "tools/sim/physics.hpp"
#include "tools/sim/scenario.hpp"

namespace {

using namespace locomanip;

struct Stats {
  double p50 = 0, p99 = 0, max = 0, mean = 0;
  std::size_t n = 0;
};
Stats Summarise(std::vector<double> v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))]; };
  s.p50 = at(0.5);
  s.p99 = at(0.99);
  s.max = v.back();
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  return s;
}

go2::LowCmdImage StandCommand(const model::RobotDescription& d) {
  go2::LowCmdImage cmd = go2::CanonicalLowCmd();
  for (int i = 0; i < 12; ++i) {
    cmd.motor_cmd[i].q = static_cast<float>(d.nominal.leg_q[static_cast<std::size_t>(i)]);
    cmd.motor_cmd[i].dq = 0;
    cmd.motor_cmd[i].kp = 60;
    cmd.motor_cmd[i].kd = 5;
  }
  return cmd;
}

std::string SelfDir() { return std::filesystem::read_symlink("/proc/self/exe").parent_path().string(); }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"locomanip bench sim: physics real-time factor and DDS command round trip"};
  std::string scenario_path = std::string(LOCOMANIP_SOURCE_DIR) + "/config/scenarios/trot_blocks.yaml";
  int steps = 20000, samples = 1500, domain = 97;
  bool json = false, skip_rtt = false;
  app.add_option("--scenario", scenario_path, "scenario for the physics benchmark");
  app.add_option("--steps", steps, "physics steps to time")->check(CLI::PositiveNumber);
  app.add_option("--samples", samples, "round trips at 500 Hz")->check(CLI::PositiveNumber);
  app.add_option("--dds-domain", domain, "DDS domain for the round trip (unique on this machine)");
  app.add_flag("--no-rtt", skip_rtt, "physics only");
  app.add_flag("--json", json, "print one JSON object");
  CLI11_PARSE(app, argc, argv);

  try {
    // --- physics ----------------------------------------------------------------------------------------------
    const model::RobotDescription description = model::LoadRobotDescription(model::DefaultRobotDescriptionPath());
    const sim::Scenario scenario = sim::LoadScenario(scenario_path);
    sim::Physics physics(description, scenario, 1, 0.001);
    sim::LegMotors motors;
    motors.Accept(StandCommand(description), 0);
    std::array<double, 12> q{}, dq{}, tau{};
    std::vector<double> step_us;
    step_us.reserve(static_cast<std::size_t>(steps));
    physics.Prepare();
    const int64_t start = runtime::MonotonicNowNs();
    for (int k = 0; k < steps; ++k) {
      const int64_t t0 = runtime::MonotonicNowNs();
      for (int i = 0; i < 12; ++i) {
        q[static_cast<std::size_t>(i)] = physics.leg_q(i);
        dq[static_cast<std::size_t>(i)] = physics.leg_dq(i);
      }
      motors.Compute(0, q, dq, &tau);  // t = 0: the command never times out
      for (int i = 0; i < 12; ++i) physics.SetLegTorque(i, tau[static_cast<std::size_t>(i)]);
      physics.Advance();
      physics.Prepare();
      step_us.push_back(static_cast<double>(runtime::MonotonicNowNs() - t0) * 1e-3);
    }
    const double wall_s = static_cast<double>(runtime::MonotonicNowNs() - start) * 1e-9;
    const double steps_per_s = steps / wall_s;
    const double rtf = steps_per_s * physics.dt();
    const Stats ps = Summarise(step_us);

    // --- round trip -------------------------------------------------------------------------------------------
    Stats rs;
    uint64_t lost = 0;
    if (!skip_rtt) {
      const std::string stack = "benchsim" + std::to_string(getpid());
      const std::string sim = SelfDir() + "/locomanip-sim";
      const pid_t child = fork();
      if (child == 0) {
        const std::string d = std::to_string(domain);
        execl(sim.c_str(), sim.c_str(), "--stack", stack.c_str(), "--clock", "wall", "--dds-domain", d.c_str(),
              "--can-link", stack.c_str(), "--duration", "0", "--quiet", static_cast<char*>(nullptr));
        _exit(127);
      }
      go2::Go2DdsConfig config;
      config.domain_id = static_cast<uint32_t>(domain);
      go2::Go2DdsParticipant participant(config);
      go2::LowCmdWriter writer(participant);
      go2::ReaderOptions ro = go2::DefaultReaderOptions<go2::LowStateImage>();
      ro.checks.head_and_level = true;
      go2::LowStateReader reader(participant, ro);
      if (!reader.WaitForWriters(1, std::chrono::seconds(20)) || !writer.WaitForReaders(1, std::chrono::seconds(20)))
        throw std::runtime_error("the simulator did not appear on DDS domain " + std::to_string(domain));
      go2::LowCmdImage cmd = StandCommand(description);
      std::vector<double> rtt_us;
      const int64_t period = 2'000'000;
      int64_t due = runtime::MonotonicNowNs() + 200'000'000;  // let discovery settle
      go2::LowStateImage state{};
      for (int i = 0; i < samples + 50; ++i) {
        runtime::WallClock().WaitUntil(due);
        due += period;
        cmd.motor_cmd[0].tau = static_cast<float>(1e-4 * (i % 7));  // a different CRC every time
        go2::LowCmdImage sealed = cmd;
        go2::StampHead(&sealed);
        go2::StampCrc(&sealed);
        const int64_t sent = runtime::MonotonicNowNs();
        writer.Write(cmd);
        bool back = false;
        while (!back && runtime::MonotonicNowNs() - sent < 20'000'000) {
          if (!reader.WaitForData(std::chrono::milliseconds(20))) continue;
          reader.TakeEach([&](const go2::LowStateImage& s) {
            if (s.reserve == sealed.crc) back = true;
            state = s;
          });
        }
        const int64_t rtt = runtime::MonotonicNowNs() - sent;
        if (i < 50) continue;  // warm-up
        if (back) rtt_us.push_back(static_cast<double>(rtt) * 1e-3);
        else ++lost;
      }
      kill(child, SIGTERM);
      int status = 0;
      waitpid(child, &status, 0);
      rs = Summarise(rtt_us);
    }

    if (json) {
      using record::JsonNumber;
      record::Json j = {
          {"physics",
           {{"scenario", scenario.name},
            {"steps", steps},
            {"dt_s", physics.dt()},
            {"steps_per_s", JsonNumber(steps_per_s)},
            {"real_time_factor", JsonNumber(rtf)},
            {"step_us",
             {{"p50", JsonNumber(ps.p50)}, {"p99", JsonNumber(ps.p99)}, {"max", JsonNumber(ps.max)}}}}}};
      if (!skip_rtt)
        j["rtt"] = {{"rate_hz", 500},
                    {"samples", rs.n},
                    {"lost", lost},
                    {"us",
                     {{"p50", JsonNumber(rs.p50)},
                      {"p99", JsonNumber(rs.p99)},
                      {"max", JsonNumber(rs.max)},
                      {"mean", JsonNumber(rs.mean)}}}};
      std::printf("%s\n", record::DumpJson(j).c_str());
    } else {
      std::printf("physics (%s, %d steps, dt %.3f ms): %.0f steps/s, real-time factor %.2f; step p50 %.1f us, "
                  "p99 %.1f us, max %.1f us\n",
                  scenario.name.c_str(), steps, physics.dt() * 1e3, steps_per_s, rtf, ps.p50, ps.p99, ps.max);
      if (!skip_rtt)
        std::printf("LowCmd -> LowState round trip at 500 Hz (%zu samples, %llu lost): median %.0f us, p99 %.0f us, "
                    "max %.0f us (includes the wait for the next 1 kHz step)\n",
                    rs.n, static_cast<unsigned long long>(lost), rs.p50, rs.p99, rs.max);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "locomanip-bench-sim: %s\n", e.what());
    return 1;
  }
  return 0;
}
