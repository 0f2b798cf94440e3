// locomanip-replay (`locomanip replay FILE`): plays a recording's sensor-side channels back into the controllers on
// the lockstep clock (replayer.hpp) and, with --compare, compares their new outputs with the recorded ones
// (compare.hpp). Exit status: 0 replayed (and, with --compare, every output within the tolerance); 1 --compare
// found a difference (the report names the channel and the field); 2 usage errors, unreadable / damaged / foreign
// files, a deployment or a process that cannot be started.
#include <CLI/CLI.hpp>
#include <limits.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "daemon/runtime/signals.hpp"
#include "tools/replay/plan_validity.hpp"
#include "tools/replay/replayer.hpp"

using namespace locomanip;

namespace {

std::string SelfDir() {
  char self[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (n <= 0) return ".";
  return std::filesystem::path(std::string(self, static_cast<std::size_t>(n))).parent_path().string();
}

// What the command line sets: the replay's and the comparison's options and the flags that choose what runs.
struct CommandLine {
  replay::ReplayOptions o;
  replay::CompareOptions co;
  bool compare = false, quiet = false;
  std::string diff_with;
  std::vector<std::string> vars, ignore, inputs;
  int fields = 5;
};

void AddOptions(CLI::App& app, CommandLine& cl) {
  replay::ReplayOptions& o = cl.o;
  replay::CompareOptions& co = cl.co;
  app.add_option("file", o.recording, "MCAP recording (locomanip run --record FILE)")->required();
  app.add_flag("--compare", cl.compare,
               "compare the new outputs with the recorded ones (exit 1 on a difference)");
  app.add_option("--tolerance", co.tolerance, "absolute tolerance per field (default 0: bit-identical)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--tolerance-field", co.field_tolerances,
                 "[CHANNEL:]FIELD=X: tolerance X for the fields with that path prefix (longest prefix wins), e.g. "
                 "go2.command:tau=0.5")
      ->check([](const std::string& rule) {
        const auto eq = rule.rfind('=');
        char* end = nullptr;
        const double x = eq == std::string::npos ? -1 : std::strtod(rule.c_str() + eq + 1, &end);
        return eq == std::string::npos || eq == 0 || end == rule.c_str() + eq + 1 || *end != '\0' || !(x >= 0)
                   ? std::string("expected [CHANNEL:]FIELD=X with X >= 0, got " + rule)
                   : std::string();
      });
  app.add_option("--outliers", co.outliers,
                 "fraction of a channel's paired messages allowed beyond the tolerance (default 0); for wall-clock "
                 "recordings, where a discrete decision may fall a cycle differently")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--ignore", cl.ignore,
                 "field not compared: FIELD or CHANNEL:FIELD, prefix of the path (header.writer_id and "
                 "nmpc.plan:solve_ms are always ignored: a pid and a wall-clock time)");
  app.add_option("--start", o.start_s, "start this many seconds after the recording's first instant")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--duration", o.duration_s, "replay this many seconds (default: to the end)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--speed", o.speed, "pace simulated time at this multiple of real time (default 0: unpaced)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--channels", o.channel_globs,
                 "inject only the recorded channels matching these globs (--diff: compare only these channels)");
  app.add_option("--input", cl.inputs,
                 "an input channel: its writer is not started, its messages are injected (default: go2.state "
                 "arm.state reference)");
  app.add_option("--run", o.run, "run exactly these processes of the deployment (default: all but the clock master, "
                                 "rank-0 processes and the writers of the inputs)");
  app.add_option("--config", o.config_path, "deployment YAML (default: the one stored in the recording)");
  app.add_option("--var", cl.vars,
                 "NAME=VALUE: override a deployment variable (default: the recorded values)");
  app.add_option("--arg", o.extra_args, "NAME:ARG: append ARG to process NAME's arguments (e.g. controller:--kp=300)");
  app.add_option("--step-ms", o.step_ms, "lockstep step (default: the recorded clock master's period)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--stack", o.stack, "stack name of the replay (default replay<pid>)");
  app.add_option("--log", o.log_path, "the controllers' output goes here (default: replay.log beside the file)");
  app.add_option(
      "--diff", cl.diff_with,
      "no replay: compare FILE's channels with this other recording's (e.g. two runs of the same lockstep "
      "deployment: the determinism check)");
  app.add_flag("--allow-damaged", o.allow_damaged, "replay the readable part of a damaged file");
  app.add_option("--fields", cl.fields, "fields shown per channel in the report")
      ->check(CLI::Range(0, 10000));
  app.add_flag("-q,--quiet", cl.quiet, "no progress lines");
}

// The replay's options from the parsed command line (--var, --input, the defaults that depend on others).
// false: a malformed --var (reported).
bool CompleteOptions(CommandLine& cl) {
  replay::ReplayOptions& o = cl.o;
  for (const auto& v : cl.vars) {
    const auto eq = v.find('=');
    if (eq == std::string::npos || eq == 0) {
      std::fprintf(stderr, "locomanip-replay: --var %s: expected NAME=VALUE\n", v.c_str());
      return false;
    }
    o.variables[v.substr(0, eq)] = v.substr(eq + 1);
  }
  if (!cl.inputs.empty()) o.inputs = cl.inputs;
  o.bin_dir = SelfDir();
  if (o.log_path.empty()) {
    o.log_path = o.recording + ".replay.log";
  }
  if (!cl.quiet)
    o.log = [](const std::string& line) { std::fprintf(stderr, "locomanip-replay: %s\n", line.c_str()); };
  return true;
}

// Whether --diff compares channel `name` of the first recording: a latest-value channel, no health or
// supervisor channel, one of --channels if given (exact names).
bool DiffCompares(const std::string& name, const replay::RecordedChannel& c,
                  const std::vector<std::string>& only) {
  if (c.kind != "latest" || name.rfind("health.", 0) == 0 || name.rfind("supervisor.", 0) == 0) return false;
  return only.empty() || std::find(only.begin(), only.end(), name) != only.end();
}

// --diff: recording against recording, every latest-value channel both have (system channels aside), paired
// by stamp. Exit status as main's.
int DiffRecordings(CommandLine& cl) {
  replay::CompareOptions& co = cl.co;
  try {
    replay::LoadOptions lo;
    lo.allow_damaged = cl.o.allow_damaged;
    const replay::Recording a = replay::LoadRecording(cl.o.recording, lo);
    const replay::Recording b = replay::LoadRecording(cl.diff_with, lo);
    co.ignore = {"header.writer_id", "nmpc.plan:solve_ms"};
    for (const auto& i : cl.ignore) co.ignore.push_back(i);
    co.exact_stamps = a.lockstep() && b.lockstep();
    std::vector<replay::ChannelComparison> results;
    for (const auto& [name, ca] : a.channels) {
      auto cb = b.channels.find(name);
      if (cb == b.channels.end() || !DiffCompares(name, ca, cl.o.channel_globs)) continue;
      // Up to the last instant both recordings have (a run stopped by a signal ends raggedly).
      int64_t to = INT64_MAX;
      for (const auto* c : {&ca, &cb->second})
        to = std::min(to, c->messages.empty() ? INT64_MIN : c->messages.back().stamp_ns);
      results.push_back(
          replay::Compare(name, *ca.layout, ca.messages, cb->second.messages, INT64_MIN, to, co));
    }
    std::printf("%s", replay::CompareReport(results, co.tolerance, cl.fields).c_str());
    bool ok = !results.empty();
    for (const auto& c : results) {
      ok &= c.ok;
      if (!c.ok) std::printf("MISMATCH %s\n", c.verdict.c_str());
    }
    if (ok)
      std::printf("MATCH: every common channel within %s\n",
                  co.tolerance > 0 ? "the tolerance" : "bit-identity");
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "locomanip-replay: %s\n", e.what());
    return 2;
  }
}

// What was replayed, and the NMPC's plan validity recorded beside replayed: fed the same inputs, would this
// solver (with the world's compute model, on the lockstep clock) have produced the plans the recorded run
// had?
void PrintReplaySummary(const std::string& recording, const replay::ReplayResult& r) {
  std::printf(
      "replayed %s: %.3f s of %s-clock recording (t = %.3f .. %.3f s) in %.1f s wall, %llu steps, %llu "
      "messages injected\n  ran %zu processes, injected %zu channels, captured %zu outputs\n",
      recording.c_str(), static_cast<double>(r.to_ns - r.from_ns) / 1e9, r.exact_clock ? "lockstep" : "wall",
      r.exact_clock ? r.from_ns / 1e9 : 0.0,
      r.exact_clock ? r.to_ns / 1e9 : static_cast<double>(r.to_ns - r.from_ns) / 1e9, r.wall_s,
      static_cast<unsigned long long>(r.steps), static_cast<unsigned long long>(r.injected_messages),
      r.started.size(), r.injected.size(), r.outputs.size());
  if (auto replayed = r.replayed.find("nmpc.plan"); replayed != r.replayed.end()) {
    const auto recorded = r.recording.channels.find("nmpc.plan");
    if (recorded != r.recording.channels.end()) {
      const replay::PlanValidity v = replay::CountPlanValidity(recorded->second.messages, r.from_ns, r.to_ns);
      std::printf("  nmpc.plan recorded: %s\n", replay::Describe(v).c_str());  // the replayed window only
    }
    std::printf("  nmpc.plan replayed: %s\n", replay::Describe(replay::CountPlanValidity(replayed->second)).c_str());
  }
}

// --compare: the replay's outputs against the recorded ones. Exit status as main's.
int CompareWithRecording(CommandLine& cl, const replay::ReplayResult& r) {
  replay::CompareOptions& co = cl.co;
  co.ignore = {"header.writer_id", "nmpc.plan:solve_ms"};
  co.exact_stamps = r.exact_clock;
  if (!r.exact_clock) {
    // A wall-clock recording: the replay's cycles are not the recorded ones (other instants, other counts), so
    // the counters and sequence numbers differ by construction.
    for (const char* f :
         {"header.seq", "header.stamp_ns", "nmpc.plan:sequence_of_state", "nmpc.plan:state_stamp_ns",
          "estimate:update_count", "estimate:sample_stamp_ns", "go2.command:state_stamp_ns",
          "go2.command:estimate_sample_stamp_ns", "go2.command:plan_stamp_ns"})
      co.ignore.push_back(f);
  }
  for (const auto& i : cl.ignore) co.ignore.push_back(i);
  if (r.exact_clock && cl.o.start_s > 0)
    std::fprintf(stderr, "locomanip-replay: warning: --start > 0: the controllers start from their initial state, "
                         "not the recorded one; expect differences at first\n");
  const auto results = replay::CompareOutputs(r, co);
  std::printf("%s", replay::CompareReport(results, co.tolerance, cl.fields).c_str());
  bool ok = !results.empty();
  for (const auto& c : results) ok &= c.ok;
  if (results.empty()) std::printf("compare: no output channel to compare\n");
  for (const auto& c : results)
    if (!c.ok) std::printf("MISMATCH %s\n", c.verdict.c_str());
  if (ok) std::printf("MATCH: every output within %s\n", co.tolerance > 0 ? "the tolerance" : "bit-identity");
  return ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CommandLine cl;
  CLI::App app{
      "locomanip replay: play a recording back into the controllers (hardware-in-loop) on the lockstep "
      "clock; --compare checks their outputs against the recorded ones"};
  AddOptions(app, cl);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (!CompleteOptions(cl)) return 2;
  runtime::InstallStopSignalHandlers();
  if (!cl.diff_with.empty()) return DiffRecordings(cl);
  replay::ReplayResult r;
  try {
    r = replay::Replay(cl.o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "locomanip-replay: %s\n", e.what());
    return 2;
  }
  for (const auto& w : r.warnings) std::fprintf(stderr, "locomanip-replay: warning: %s\n", w.c_str());
  PrintReplaySummary(cl.o.recording, r);
  if (!cl.compare) return 0;
  return CompareWithRecording(cl, r);
}
