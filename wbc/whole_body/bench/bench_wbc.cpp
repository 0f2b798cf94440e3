// locomanip bench wbc: the WBC's cycle time (model + QP of eq. (12), WholeBodyController::Compute) on a recorded
// trot. The inputs are the QP inputs locomanip-wbc saw in a real closed-loop run (--dump-inputs); without
// --inputs the benchmark first records one: `locomanip run` of config/sim.yaml on flat ground, trotting forward,
// for --record-s simulated seconds. Each input is then solved as in the loop (warm start from the previous
// cycle's active set) and, as the reference measured in the same process, with the warm start off.
//
// Prints median / p99 / max and QP iterations for both and the ratio of medians; --json prints
// {"p50_ms", "p99_ms", "max_ms", "iterations_mean", "iterations_max", "cold": {...}, "ratio_p50_cold_over_warm",
//  "cycles", "inputs"}.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "locomanip/model/description.hpp"
#include "locomanip/model/srb.hpp"
#include "record/json.hpp"
#include "wbc/whole_body/input_log.hpp"
#include "wbc/whole_body/whole_body_controller.hpp"

namespace {

using namespace locomanip;

struct Stats {
  double p50 = 0, p99 = 0, max = 0, iterations_mean = 0;
  int iterations_max = 0, failures = 0;
};

Stats Measure(wbc::WholeBodyController& wbc, const std::vector<wbc::WbcInputRecord>& log, int repeat) {
  std::vector<double> ms;
  ms.reserve(log.size() * static_cast<std::size_t>(repeat));
  wbc::WbcInput in;
  wbc::WbcOutput out;
  Stats s;
  long iterations = 0;
  for (int r = 0; r < repeat; ++r) {
    for (const auto& rec : log) {
      wbc::FromRecord(rec, &in);
      const auto t0 = std::chrono::steady_clock::now();
      const wbc::QpStatus st = wbc.Compute(in, &out);
      const auto t1 = std::chrono::steady_clock::now();
      ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      if (st != wbc::QpStatus::kOptimal) ++s.failures;
      iterations += out.iterations;
      s.iterations_max = std::max(s.iterations_max, out.iterations);
    }
  }
  std::sort(ms.begin(), ms.end());
  const auto at = [&](double q) { return ms[std::min(ms.size() - 1, static_cast<std::size_t>(q * (ms.size() - 1) + 0.5))]; };
  s.p50 = at(0.5);
  s.p99 = at(0.99);
  s.max = ms.back();
  s.iterations_mean = static_cast<double>(iterations) / static_cast<double>(ms.size());
  return s;
}

std::string SelfDirectory() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return ".";
  return std::filesystem::path(std::string(buf, static_cast<std::size_t>(n))).parent_path().string();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"locomanip bench wbc: WBC cycle time (model + eq. (12) QP) on a recorded trot"};
  std::string inputs, robot_path = model::DefaultRobotDescriptionPath();
  double record_s = 10.0;
  int repeat = 3;
  bool json = false;
  app.add_option("--inputs", inputs, "QP inputs recorded by locomanip-wbc --dump-inputs (default: record a trot)");
  app.add_option("--record-s", record_s, "simulated seconds of trot to record when --inputs is not given")
      ->check(CLI::Range(4.0, 120.0));
  app.add_option("--repeat", repeat, "passes over the recording")->check(CLI::Range(1, 100));
  app.add_option("--robot", robot_path, "robot description YAML");
  app.add_flag("--json", json, "print the figures as JSON");
  CLI11_PARSE(app, argc, argv);

  try {
    if (inputs.empty()) {
      const std::string dir = "/tmp/locomanip_bench_wbc_" + std::to_string(::getpid());
      inputs = dir + "/wbc_inputs.bin";
      const std::string cmd = SelfDirectory() + "/locomanip run --stack benchwbc" + std::to_string(::getpid()) +
                              " --scenario " + std::string(LOCOMANIP_SOURCE_DIR) + "/config/scenarios/flat.yaml" +
                              " --var dds_domain=" + std::to_string(200 + ::getpid() % 30) +
                              " --var wbc_dump=" + inputs + " --duration " + std::to_string(record_s) + " --out " +
                              dir + " > " + dir + ".log 2>&1";
      std::fprintf(stderr, "bench wbc: recording %.0f s of trot (locomanip run, log %s.log) ...\n", record_s,
                   dir.c_str());
      std::filesystem::create_directories(dir);
      if (std::system(cmd.c_str()) != 0)
        throw std::runtime_error("recording run failed: see " + dir + ".log and " + dir + "/stack.log");
    }
    const std::vector<wbc::WbcInputRecord> log = wbc::ReadInputLog(inputs);
    if (log.empty()) throw std::runtime_error(inputs + ": no tracking cycles recorded");
    const auto description = model::LoadRobotDescription(robot_path);
    const model::SrbParameters srb = model::ComputeSrbParameters(description);
    wbc::WholeBodyController warm(model::BuildRobotModel(description), srb.p_TC_T, wbc::WbcConfig{});
    wbc::WholeBodyController cold(model::BuildRobotModel(description), srb.p_TC_T, wbc::WbcConfig{});
    cold.set_warm_start(false);
    const Stats w = Measure(warm, log, repeat);
    const Stats c = Measure(cold, log, repeat);
    const double ratio = w.p50 > 0 ? c.p50 / w.p50 : 0.0;
    if (json) {
      using record::JsonNumber;
      const auto stats = [](const Stats& s) {
        return record::Json{
            {"p50_ms", JsonNumber(s.p50)},        {"p99_ms", JsonNumber(s.p99)},
            {"max_ms", JsonNumber(s.max)},        {"iterations_mean", JsonNumber(s.iterations_mean)},
            {"iterations_max", s.iterations_max}, {"failures", s.failures}};
      };
      record::Json j = stats(w);  // the warm-started cycle, as the loop runs it
      j["cold"] = stats(c);
      j["ratio_p50_cold_over_warm"] = JsonNumber(ratio);
      j["cycles"] = log.size() * static_cast<std::size_t>(repeat);
      j["inputs"] = inputs;
      std::printf("%s\n", record::DumpJson(j).c_str());
    } else {
      std::printf("WBC cycle (model + QP, n = 52), %zu recorded trot cycles × %d passes (%s)\n", log.size(), repeat,
                  inputs.c_str());
      std::printf("%-26s %9s %9s %9s %10s %8s %8s\n", "", "p50_ms", "p99_ms", "max_ms", "iter_mean", "iter_max",
                  "failed");
      std::printf("%-26s %9.4f %9.4f %9.4f %10.2f %8d %8d\n", "warm start (as the loop)", w.p50, w.p99, w.max,
                  w.iterations_mean, w.iterations_max, w.failures);
      std::printf("%-26s %9.4f %9.4f %9.4f %10.2f %8d %8d\n", "reference: cold start", c.p50, c.p99, c.max,
                  c.iterations_mean, c.iterations_max, c.failures);
      std::printf("ratio of medians cold / warm: %.2f   (target p99 ≤ 0.3 ms: %s)\n", ratio,
                  w.p99 <= 0.3 ? "met" : "NOT met");
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "locomanip bench wbc: %s\n", e.what());
    return 1;
  }
  return 0;
}
