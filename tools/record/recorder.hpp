// The recording loop behind `locomanip record` (record_main.cpp parses the options): attaches to every latest
// and ring channel of a stack (re-scanning /dev/shm periodically for new ones), polls them and writes each
// message as JSON into an MCAP file (message_codec.hpp, mcap_writer.hpp). Not real-time: it runs beside the
// stack and only reads shared memory, so it cannot disturb the writers (ipc/DESIGN.md: readers never block
// writers).
//
// Per message: log_time = MsgHeader.stamp_ns (the stack's clock: CLOCK_MONOTONIC, or simulated time on the
// lockstep clock), publish_time = CLOCK_MONOTONIC when the recorder read it, sequence = MsgHeader.seq (low 32
// bits). Latest-value channels: every new publication seen (skipped ones are counted); rings: every message,
// with exact losses. Memory is bounded by the writer's chunk size.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "record/mcap_writer.hpp"

namespace locomanip::record {

struct RecorderOptions {
  std::string stack;
  std::string output;
  double duration_s = 0;                   // 0: until stop() says so
  std::vector<std::string> channel_globs;  // fnmatch patterns; empty: every channel
  double rescan_period_s = 1.0;
  double poll_period_s = 0.001;
  double flush_period_s = 1.0;  // write the open chunk at least this often (bounds a crash's loss)
  WriterOptions writer;
  std::vector<std::string> config_files;  // stored verbatim as metadata
  StringMap deployment;                   // Metadata "locomanip.deployment" (clock, var.<name>, ...) if not empty
  std::vector<std::string> command_line;
  std::string version;
  std::string git_revision;
  std::function<bool()> stop;                   // polled every cycle; true: finish the file
  std::function<void(const std::string&)> log;  // progress lines (attach, skip); may be empty
};

struct ChannelSummary {
  std::string channel;
  std::string type_name;
  std::string kind;  // "latest" | "ring"
  uint64_t messages = 0;
  uint64_t lost = 0;     // ring: overwritten before the recorder read them
  uint64_t skipped = 0;  // latest: publications between two polls (by design of latest-value channels)
  uint64_t first_seq = 0;
  uint64_t last_seq = 0;
};

struct RecordSummary {
  std::string output;
  std::string stop_reason;  // "duration", "signal"
  double duration_s = 0;
  uint64_t messages = 0;
  uint64_t bytes = 0;
  std::vector<ChannelSummary> channels;
  std::vector<std::string> not_recorded;  // "channel: reason"
};

// Records until the duration elapses or stop() returns true, then finishes the file. Throws McapError (cannot
// write the output) or std::runtime_error (a --config-file that cannot be read) before recording starts.
RecordSummary Record(const RecorderOptions& options);

// The same recording driven from outside, one poll per Step(): `locomanip-record --clock lockstep` calls it from
// a lockstep participant's cycle (rank 7, every step of the clock master), so that every publication of every
// latest-value channel is in the file (on the lockstep clock the stack runs faster than any wall-clock poll);
// the clock also waits for the recorder, so nothing is missed from time 0. duration_s / stop / poll_period_s
// are not used; Finish() does the last scan and poll and closes the file.
class Recorder {
 public:
  explicit Recorder(const RecorderOptions& options);  // throws as Record() does; writes the start metadata
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;
  void Step();
  RecordSummary Finish(const std::string& stop_reason);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

std::string SummaryText(const RecordSummary& s);
std::string SummaryJson(const RecordSummary& s);

}  // namespace locomanip::record
