// Who else commands the legs: the rt/lowcmd writers on our DDS domain that are not the Go2 driver's own.
//
// The robot obeys every LowCmd it receives, from whichever writer. On the Go2 the built-in sport-mode service
// publishes LowCmd until it is released (README.md, "Real-robot bring-up"), and any program on the domain can
// do the same; in the simulator a second writer changed the run's outcome. So the driver must know whether it
// is the only commander. Only writers count: the robot (or the simulator) reads rt/lowcmd and writes
// rt/lowstate, so on a healthy link the driver's writer is the only one, and any other is a second commander.
//
// LowCmdWriterWatch holds a reader on rt/lowcmd in the driver's own participant (its QoS matches every writer
// a default reader such as the robot's matches: best effort, volatile, both data representations) and lists
// the writers matched with it (dds_get_matched_publications / dds_get_matched_publication_data), leaving out
// those whose participant GUID is the driver's (the reader also ignores its own participant, so the driver's
// writer is never delivered to it). Each foreign writer is named by the properties Cyclone DDS announces for
// its participant (__ProcessName, __Pid, __Hostname; empty when a peer does not announce them) and by its
// GUID.
//
// ForeignCommanderMonitor runs the watch on a thread of its own every `period` and hands the count to the
// real-time loop through an atomic: the query allocates and takes Cyclone's locks, so it never runs in the
// loop.
//
// RT class: construction throws std::runtime_error naming the entity and domain; Poll allocates (non-RT);
// ForeignCommanderMonitor::count() is @realtime (one relaxed atomic load).
#pragma once

#include <dds/dds.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "drivers/go2/dds_link.hpp"

namespace locomanip::go2 {

// One rt/lowcmd writer of another participant.
struct ForeignWriter {
  std::string writer_guid;       // 32 hex digits
  std::string participant_guid;  // 32 hex digits
  std::string process;           // the participant's __ProcessName, "" if not announced
  std::string pid;               // __Pid
  std::string host;              // __Hostname
};

// "process 'sport_mode' pid 873 on host 'unitree', writer 0110ab…": what an operator needs to find it.
std::string Describe(const ForeignWriter& w);

// "another LowCmd publisher on domain N: sport mode still on?": the driver's fault text (60 characters at
// most for Cyclone's domain ids 0..232, so it fits ProcessHealth::status_text).
std::string ForeignCommanderReason(uint32_t domain_id);

class LowCmdWriterWatch {
 public:
  explicit LowCmdWriterWatch(Go2DdsParticipant& participant);
  ~LowCmdWriterWatch();
  LowCmdWriterWatch(const LowCmdWriterWatch&) = delete;
  LowCmdWriterWatch& operator=(const LowCmdWriterWatch&) = delete;

  // The rt/lowcmd writers matched now whose participant is not ours. Also drains the samples they sent, so
  // the reader's cache never holds more than its depth (counted in foreign_samples()). Not real-time.
  std::vector<ForeignWriter> Poll();
  uint64_t foreign_samples() const noexcept { return foreign_samples_; }
  uint32_t domain_id() const noexcept { return domain_id_; }

 private:
  // Fills w's process, pid and host from the participant's announced properties.
  void NameParticipant(ForeignWriter* w, const dds_guid_t& participant_key) const;

  uint32_t domain_id_;
  dds_guid_t own_participant_{};
  dds_entity_t topic_ = 0;
  dds_entity_t reader_ = 0;
  dds_entity_t participants_ = 0;  // DCPSParticipant built-in reader: the names of the writers' participants
  uint64_t foreign_samples_ = 0;
};

class ForeignCommanderMonitor {
 public:
  // Called on the monitor's thread whenever the set of foreign writers changes (logging).
  using OnChange = std::function<void(const std::vector<ForeignWriter>& writers)>;
  // Called on the monitor's thread when a poll fails after one that did not (the count keeps its last value).
  using OnError = std::function<void(const std::string& what)>;

  ForeignCommanderMonitor(Go2DdsParticipant& participant, std::chrono::milliseconds period,
                          OnChange on_change, OnError on_error = {});
  ~ForeignCommanderMonitor();  // stops and joins the thread
  ForeignCommanderMonitor(const ForeignCommanderMonitor&) = delete;
  ForeignCommanderMonitor& operator=(const ForeignCommanderMonitor&) = delete;

  // Foreign rt/lowcmd writers at the last poll. @realtime.
  uint32_t count() const noexcept { return count_.load(std::memory_order_relaxed); }
  // Polls done so far (a test waits for one to be sure the watch has looked). @realtime.
  uint64_t polls() const noexcept { return polls_.load(std::memory_order_relaxed); }

 private:
  void Run(std::chrono::milliseconds period);

  LowCmdWriterWatch watch_;
  OnChange on_change_;
  OnError on_error_;
  std::atomic<uint32_t> count_{0};
  std::atomic<uint64_t> polls_{0};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace locomanip::go2
