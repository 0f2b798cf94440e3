// The kino-centroidal baseline in the full stack: `locomanip run --controller kinocentroidal` (simulator,
// drivers, scripted teleop, estimator, locomanip-nmpc-kinocentroidal, the same WBC with the arm joint PD of
// config/kinocentroidal.yaml) on flat ground on the lockstep clock, judged by the simulator's ground truth.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>

#include "dds_domain.hpp"
#include "read_file.hpp"
#include "stack_harness.hpp"

namespace locomanip::test {
namespace {


TEST(KinoCentroidalStack, TrotsForwardOnFlatGroundWithoutFalling) {
  const std::string source = std::getenv("LOCOMANIP_SOURCE_DIR");
  const std::string stack = "kc" + std::to_string(::getpid());
  const std::string out = "/tmp/locomanip_kinocentroidal_" + stack;
  const test::LockedDdsDomain locked;
  const int domain = locked.id();
  // trot_forward: stand until 3 s, ramp to 0.5 m/s by 5 s, hold: 8 s command ≈ 2 m.
  const std::string cmd = BinDir() + "/locomanip run --config " + source +
                          "/config/sim.yaml --controller kinocentroidal" + " --stack " + stack +
                          " --scenario " + source + "/config/scenarios/flat.yaml --var teleop=" + source +
                          "/config/teleop/trot_forward.yaml --var dds_domain=" + std::to_string(domain) +
                          " --duration 8 --out " + out + " --summary-json " + out + "/summary.json";
  const CommandResult r = RunShell(cmd);
  const std::string json = ReadFile(out + "/summary.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(JsonBool(json, "faulted")) << json;
  EXPECT_FALSE(JsonBool(json, "fell")) << "fell at t = " << JsonNumber(json, "fall_time_s") << " s\n"
                                       << r.output;
  EXPECT_LE(JsonNumber(json, "max_abs_roll_rad"), 0.35);
  EXPECT_LE(JsonNumber(json, "max_abs_pitch_rad"), 0.35);
  EXPECT_GE(JsonNumber(json, "distance_m"), 1.0) << json;
  EXPECT_GE(JsonNumber(json, "nmpc_valid_fraction"), 0.95) << json;
  std::printf(
      "[ result   ] kino-centroidal, flat, 8 s: distance %.2f m, max roll %.3f pitch %.3f rad, mean |v err| "
      "%.3f m/s, NMPC valid %.1f %%, solve p50 %.1f p99 %.1f ms\n",
      JsonNumber(json, "distance_m"), JsonNumber(json, "max_abs_roll_rad"),
      JsonNumber(json, "max_abs_pitch_rad"), JsonNumber(json, "track_v_err_mean_mps"),
      100 * JsonNumber(json, "nmpc_valid_fraction"),
      JsonNumber(json, "nmpc_solve_ms_p50"), JsonNumber(json, "nmpc_solve_ms_p99"));
}

}  // namespace
}  // namespace locomanip::test
