// Hardware-in-loop replay (`locomanip replay`): a recording's sensor-side channels are played back into a fresh
// stack on the lockstep clock while the controllers run for real.
//
//   processes   from the recorded deployment (the config file and variables the recorder stored; --config/--var
//               override): the clock master (simulator), rank-0 processes (drivers) and the writers of the input
//               channels (teleop writes `reference`) are *not* started; every other process is (estimator, nmpc,
//               controller), with the deployment's args (+ --arg NAME:ARG extras), on a private stack.
//   clock       the replayer is the lockstep clock master, like locomanip-sim: at each step t of the recorded
//               master's grid (1 kHz for the simulator) it publishes every recorded input message with stamp <= t
//               — raw, with its recorded header (LatestWriter::PublishRaw) — and then AdvanceTo(t), so the
//               rank 1..3 controllers read exactly what the drivers had published at rank 0 of that instant.
//   injected    the input channels (default go2.state, arm.state, reference; --input replaces the list),
//               --channels globs filtering them. Channels of silenced processes that no controller reads
//               (sim.truth: evaluation only, stamped in simulated time even on the wall clock) are not injected;
//               health/log/supervisor channels never are.
//   supervisor  not run: the replayer publishes supervisor.status itself — mode RUNNING for a lockstep
//               recording (its time starts only once the stack is armed), the recorded mode at each instant for a
//               wall-clock one (its supervisor.status stamps are on the same clock) — every 10 ms from a thread of
//               its own and at once on a mode change, stamped with the wall clock as a supervisor does, so the
//               controllers' wall-clock check of its age (drivers::SupervisorGate) does not depend on how long
//               one step of the clock takes.
//   outputs     after each AdvanceTo the replayer reads every channel the running processes wrote in the
//               recording (estimate, nmpc.plan, go2.command, arm.command) and keeps each new message.
// Wall-clock recordings are replayed the same way on a lockstep grid anchored at the recording's first stamp.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "tools/replay/compare.hpp"
#include "tools/replay/recording.hpp"

namespace locomanip::replay {

struct ReplayOptions {
  std::string recording;
  std::string config_path;                      // empty: the deployment stored in the recording
  std::map<std::string, std::string> variables; // on top of the recorded ones
  std::vector<std::string> extra_args;          // "NAME:ARG": ARG appended to process NAME's arguments
  std::vector<std::string> run;                 // process names to run (empty: the automatic choice above)
  std::vector<std::string> inputs = {"go2.state", "arm.state", "reference"};  // their writers are silenced
  std::vector<std::string> channel_globs;       // inject only matching channels (empty: all eligible)
  double start_s = 0;      // offset from the recording's first instant
  double duration_s = 0;   // 0: to the end of the recording
  double speed = 0;        // simulated time paced at speed x real time; 0: as fast as the controllers go
  double step_ms = 0;      // lockstep step; 0: the recorded deployment's clock-master rate (1 ms for the simulator)
  std::string stack;       // empty: "replay<pid>"
  std::string bin_dir;     // where the controllers' executables are
  std::string log_path;    // the controllers' stdout/stderr (empty: inherited)
  bool allow_damaged = false;
  double startup_timeout_s = 60;
  std::function<void(const std::string&)> log;  // progress lines
};

struct ReplayResult {
  Recording recording;
  std::vector<std::string> started;   // processes run
  std::vector<std::string> silenced;  // deployment processes not started
  std::vector<std::string> injected;  // channels played back
  std::vector<std::string> outputs;   // channels captured
  std::map<std::string, std::vector<RecordedMessage>> replayed;  // per output channel
  int64_t from_ns = 0, to_ns = 0;     // replayed window of simulated time
  uint64_t steps = 0;
  uint64_t injected_messages = 0;
  double wall_s = 0;
  bool exact_clock = true;  // the recording was on the lockstep clock
  std::vector<std::string> warnings;
};

// Runs the replay. Throws ReplayError for anything that prevents it (file, deployment, a process that does not
// start or dies).
ReplayResult Replay(const ReplayOptions& options);

// Compares every output channel (or the `channels` given) with the recording.
std::vector<ChannelComparison> CompareOutputs(const ReplayResult& result, const CompareOptions& options,
                                              const std::vector<std::string>& channels = {});

}  // namespace locomanip::replay
