// The supervisor's black box: the last N seconds of every shared-memory channel of the stack, kept in memory
// and written as an MCAP file (the format of locomanip-record, record/README.md) when the stack enters
// FAULT or an operator sends the supervisor SIGUSR1.
//
// Sampling (Poll, once per supervisor cycle, 100 Hz on the wall clock): every latest and ring segment of the
// stack is tapped read-only (record::ChannelTap: readers never disturb writers, ipc/DESIGN.md). A
// latest-value channel gives its newest message when it changed since the last cycle (at most one per cycle:
// a 500 Hz channel is kept at the supervisor's 100 Hz, the skipped publications are counted); a ring (log.*)
// is drained, every message. Each message is stored raw, with the CLOCK_MONOTONIC time it was read; its
// header keeps seq and stamp.
//
// Memory: fixed at attach time, never grown. A latest channel gets ceil((seconds + after_s)·rate) + 2 slots —
// the most samples one channel can yield in the window, since the supervisor's loop keeps phase and skips
// late cycles rather than bursting — a ring channel `ring_messages` slots; each slot is one message. A
// channel whose slots would take the total beyond max_mb is not kept (logged, and named in the file). Nothing
// is allocated per cycle once every channel is attached (a rescan of /dev/shm every second lists the
// segments).
//
// Dump: Trigger() marks the instant; recording goes on for after_s (so the file shows the FAULT/DAMPING
// status and the drivers' reaction), then a writer thread encodes the window [trigger - seconds, trigger +
// after_s] (JSON through the field tables, zstd chunks) into `<dir>/blackbox-<stack>-<local
// time>.mcap.partial` and renames it to .mcap when complete, then deletes the oldest files of the stack
// beyond `keep`. A thread and not a child process: the history is shared without a copy (a fork of a process
// with mlockall'd memory copies every page the parent then touches, and the supervisor's waitpid(-1) reaper
// would take the child for one of the stack's); the thread runs at nice 19 / SCHED_OTHER whatever the
// supervisor's own policy is. While it writes (typically well under a second for 10 s of a full stack),
// Poll() leaves the history untouched: the taps keep their place, so afterwards ring messages overwritten
// meanwhile are counted as lost and latest channels resume at their newest.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "daemon/supervisor/deployment_config.hpp"
#include "record/channel_tap.hpp"
#include "record/message_layout.hpp"

namespace locomanip::daemon {

// What the file says about where it comes from (Metadata records, as locomanip-record writes them, so that
// `locomanip replay` can bring the same controllers up again).
struct BlackBoxContext {
  std::string stack;
  std::string clock;        // "wall" | "lockstep"
  std::string config_path;  // the deployment file
  std::string config_content;
  std::map<std::string, std::string> variables;
  double supervisor_rate_hz = 100;
  std::string version, git_revision;
};

struct BlackBoxDump {
  bool ok = false;
  std::string path;   // the file written (or the one that could not be)
  std::string error;  // when !ok
  std::string trigger, reason;
  uint64_t messages = 0;
  std::size_t channels = 0;
  double span_s = 0;  // first to last message, by read time
  uint64_t bytes = 0;
  double write_s = 0;  // wall time the writer thread took
};

class BlackBox {
 public:
  BlackBox(const BlackBoxConfig& config, BlackBoxContext context);
  ~BlackBox();  // waits for a dump being written
  BlackBox(const BlackBox&) = delete;
  BlackBox& operator=(const BlackBox&) = delete;

  bool enabled() const noexcept { return config_.seconds > 0; }
  // Once per supervisor cycle: rescans for new segments when due, samples every channel, starts the writer
  // when a triggered dump's after_s has elapsed.
  void Poll(int64_t now_ns);
  // Asks for a dump of the window ending after_s from now. False (and *why) when one is already pending or
  // being written, or the black box is disabled. `reason` goes into the file's metadata
  // (locomanip.black_box).
  bool Trigger(int64_t now_ns, const std::string& trigger, const std::string& reason, int64_t stack_clock_ns,
               std::string* why);
  // A finished dump, once (the writer thread is joined here, from the supervisor's loop, which logs it).
  std::optional<BlackBoxDump> TakeFinished();
  // Shutdown: a pending dump is written now, a running one awaited; returns what was written (if anything).
  std::optional<BlackBoxDump> Flush(int64_t now_ns);

  std::size_t reserved_bytes() const noexcept { return reserved_; }
  std::size_t channels() const noexcept { return tracks_.size(); }
  // One line per scan that attached or refused channels (empty otherwise), for the supervisor's log.
  std::string TakeAttachReport();

 private:
  struct Track {
    std::string name;
    std::unique_ptr<record::ChannelTap> tap;
    const record::MessageLayout* layout = nullptr;
    record::TapInfo info;
    uint32_t capacity = 0;
    std::vector<char> data;        // capacity × message_size, preallocated
    std::vector<int64_t> read_ns;  // per slot
    uint64_t pushed = 0;           // messages stored since attach (slot = pushed % capacity)
    uint64_t evicted_in_window =
        0;  // overwritten while younger than the window (a ring faster than its slots)
    uint64_t lost_before = 0, skipped_before = 0;  // of taps replaced after a segment was re-created
  };
  struct Pending {
    int64_t trigger_ns = 0;
    int64_t write_at_ns = 0;
    int64_t stack_clock_ns = 0;
    int64_t realtime_ns = 0;
    std::string trigger, reason;
  };

  void Scan();
  void Sample(Track& t, int64_t now_ns);
  void StartWriter(int64_t now_ns);
  BlackBoxDump Write(const Pending& p, int64_t until_ns) const;
  void PruneOldFiles() const;

  const BlackBoxConfig config_;
  const BlackBoxContext context_;
  const int64_t window_ns_;
  std::vector<std::unique_ptr<Track>> tracks_;
  std::map<std::string, std::string> refused_;  // channel → reason
  std::size_t reserved_ = 0;
  int64_t next_scan_ns_ = 0;
  std::string attach_report_;
  std::vector<char> scratch_;  // one message, so that a torn read never touches the history
  std::optional<Pending> pending_;
  std::optional<BlackBoxDump> finished_;
  std::thread writer_;
  std::atomic<bool> writing_{false};
  std::atomic<bool> written_{false};
  BlackBoxDump result_;  // owned by the writer thread until written_ is set
};

// SIGUSR1 → an operator dump request, read (and cleared) by the supervisor's loop.
void InstallBlackBoxSignalHandler();
bool TakeBlackBoxSignal();

}  // namespace locomanip::daemon
