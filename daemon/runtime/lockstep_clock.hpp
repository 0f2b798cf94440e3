// The lockstep simulated clock: one master, up to kMaxParticipants periodic participants, in a shared-memory
// segment "clock" of the stack.
//
// Protocol (all fields atomics in the segment):
//   participant  Register(name, period, rank) takes a free slot; WaitUntil(due) stores next_due = due, bumps
//                done_word (the master may be waiting for it to finish the previous cycle), then sleeps on
//                turn_word until a master exists (master_pid != 0), now >= due and turn_rank == its rank.
//   master       AdvanceTo(t): now = t; for rank r = 0 .. kMaxRank: if some active participant of rank r has
//                next_due <= t, set turn_rank = r, wake everyone, and wait until all of them have next_due > t
//                (they ran and asked for their next cycle). Then turn_rank = -1 and AdvanceTo returns; the master
//                does its own work for [t, t + dt) (a physics step) before the next AdvanceTo.
// Ranks order the cycles that are due at the same instant, which is what makes a run deterministic: drivers (0)
// publish state before the estimator (1), the NMPC (2) and the WBC (3) read it. A participant that dies is
// dropped; one that does not finish within `evict_after_ns` of wall time (SIGSTOP, a hang) is evicted so that
// the rest of the stack — the supervisor and the drivers' safe states included — keeps running, and the master
// reports whom it evicted.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "daemon/runtime/clock.hpp"
#include "ipc/segment.hpp"

namespace locomanip::runtime {

inline constexpr int kMaxParticipants = 32;
inline constexpr int kMaxRank = 7;

namespace detail {
enum ParticipantState : uint32_t { kFree = 0, kActive = 1, kEvicted = 2, kClaiming = 3 };

struct alignas(64) LockstepParticipant {
  std::atomic<uint32_t> state;
  std::atomic<int32_t> pid;
  int64_t period_ns;
  int32_t rank;
  uint32_t reserved;
  std::atomic<int64_t> next_due_ns;
  std::atomic<uint64_t> cycles;  // cycles started on this clock
  char name[32];
  std::atomic<uint64_t> start_time;  // ipc::ProcessStartTime of pid: a reused pid is not this participant
};

struct alignas(64) LockstepControl {
  std::atomic<int64_t> now_ns;
  std::atomic<uint32_t> turn_word;  // participants sleep on it
  std::atomic<int32_t> turn_rank;
  std::atomic<uint32_t> done_word;  // the master sleeps on it
  std::atomic<int32_t> master_pid;
  std::atomic<uint32_t> stopped;
  std::atomic<int32_t> waiting_on;  // participant index the master waits for, -1 if none (for health)
  std::atomic<uint64_t> evictions;
  std::atomic<uint64_t> advances;
  LockstepParticipant participants[kMaxParticipants];
};
}  // namespace detail

ipc::SegmentSpec LockstepClockSpec();

// A periodic process's view of the lockstep clock.
class LockstepClock final : public Clock {
 public:
  // Attaches to (or creates) the stack's clock segment and registers. Throws ipc::Error when the clock is full.
  LockstepClock(const std::string& stack, const std::string& name, int64_t period_ns, int rank);
  ~LockstepClock() override;
  int64_t Now() const noexcept override;
  WaitStatus WaitUntil(int64_t t_ns) noexcept override;
  bool simulated() const noexcept override { return true; }
  int slot() const noexcept { return slot_; }

 private:
  detail::LockstepControl* control() const noexcept;
  ipc::SharedSegment segment_;
  int slot_ = -1;
  int rank_ = 0;
};

struct ParticipantInfo {
  int slot;
  std::string name;
  int32_t pid;
  int rank;
  int64_t period_ns;
  int64_t next_due_ns;
  uint64_t cycles;
  bool evicted;
};

// The single owner of simulated time.
class LockstepMaster {
 public:
  LockstepMaster(const std::string& stack, int64_t start_ns = 0, int64_t evict_after_ns = 2'000'000'000);
  ~LockstepMaster();  // stops the clock: participants' WaitUntil returns kStopped

  // Runs every cycle due at or before t_ns, rank by rank. Returns false if a stop was requested meanwhile.
  bool AdvanceTo(int64_t t_ns) noexcept;
  int64_t Now() const noexcept;
  // Waits (wall time) until `count` participants are registered, or timeout. For start-up ordering.
  bool WaitForParticipants(int count, int64_t timeout_ns) const;
  // Waits (wall time) until every registered participant is parked in a WaitUntil, or timeout; on timeout the
  // names of those that are not go to *not_parked. A participant is not due until its first WaitUntil
  // (AdvanceTo does not wait for it), so one that has declared itself ready but not yet reached its loop when
  // time starts would begin on a later grid instant: how far later would depend on the machine's load. Call
  // this before the first AdvanceTo of a run that must be reproducible.
  bool WaitForParked(int64_t timeout_ns, std::string* not_parked = nullptr) const;
  std::vector<ParticipantInfo> Participants() const;
  uint64_t evictions() const noexcept;
  // Cycles started by the participant named `name` (-1 slot lookup each call: setup/diagnostics only).
  uint64_t CyclesOf(const std::string& name) const;
  void Stop() noexcept;

 private:
  detail::LockstepControl* control() const noexcept;
  ipc::SharedSegment segment_;
  int64_t evict_after_ns_;
};

// Reads the clock segment of a stack without participating (health tool). Empty if the stack has none.
std::vector<ParticipantInfo> InspectLockstepClock(const std::string& stack, int64_t* now_ns, int32_t* master_pid,
                                                  int32_t* waiting_on);

}  // namespace locomanip::runtime
