#include "daemon/runtime/lockstep_clock.hpp"

#include <unistd.h>

#include <climits>
#include <cstring>
#include <thread>

#include "ipc/futex.hpp"
#include "ipc/message.hpp"
#include "ipc/messages/system.hpp"

namespace locomanip::runtime {

using detail::LockstepControl;
using detail::LockstepParticipant;

namespace {
constexpr int64_t kParticipantPollNs = 100'000'000;  // re-check stop requests this often while waiting
constexpr int64_t kMasterPollNs = 20'000'000;        // re-check participant liveness this often
}  // namespace

ipc::SegmentSpec LockstepClockSpec() {
  const uint64_t hash = ipc::Fnv1aU64(sizeof(LockstepControl), ipc::Fnv1a("locomanip.LockstepClock/1"));
  return ipc::SegmentSpec{"clock",
                          ipc::SegmentKind::kClock,
                          hash,
                          static_cast<uint32_t>(sizeof(LockstepParticipant)),
                          kMaxParticipants,
                          sizeof(ipc::SegmentHeader) + sizeof(LockstepControl),
                          "locomanip.LockstepClock"};
}

// ---------------------------------------------------------------------------------------------- participant

LockstepClock::LockstepClock(const std::string& stack, const std::string& name, int64_t period_ns, int rank)
    : segment_(ipc::SharedSegment::OpenOrCreate(stack, LockstepClockSpec())), rank_(rank) {
  if (rank < 0 || rank > kMaxRank) throw ipc::Error("lockstep rank " + std::to_string(rank) + " outside 0.." +
                                                    std::to_string(kMaxRank) + " for '" + name + "'");
  LockstepControl* c = control();
  const int32_t me = static_cast<int32_t>(::getpid());
  for (int i = 0; i < kMaxParticipants && slot_ < 0; ++i) {
    LockstepParticipant& p = c->participants[i];
    uint32_t st = p.state.load(std::memory_order_acquire);
    // A slot is free, or held by a process that no longer exists (crash leftover).
    const bool reclaimable =
        st == detail::kFree || !ipc::ProcessRunning(p.pid.load(std::memory_order_acquire),
                                                    p.start_time.load(std::memory_order_acquire));
    if (!reclaimable || st == detail::kClaiming) continue;
    if (!p.state.compare_exchange_strong(st, detail::kClaiming, std::memory_order_acq_rel)) continue;
    p.pid.store(me, std::memory_order_relaxed);
    p.start_time.store(ipc::SelfStartTime(), std::memory_order_relaxed);
    p.period_ns = period_ns;
    p.rank = rank;
    p.next_due_ns.store(INT64_MAX, std::memory_order_relaxed);  // not due until its first WaitUntil
    p.cycles.store(0, std::memory_order_relaxed);
    ipc::CopyText(p.name, name.c_str());
    p.state.store(detail::kActive, std::memory_order_release);  // SYNC POINT: fields before kActive
    slot_ = i;
  }
  if (slot_ < 0) throw ipc::Error("lockstep clock of stack '" + stack + "' is full (" +
                                  std::to_string(kMaxParticipants) + " participants)");
}

LockstepClock::~LockstepClock() {
  if (slot_ >= 0) {
    LockstepControl* c = control();
    c->participants[slot_].state.store(detail::kFree, std::memory_order_release);
    c->done_word.fetch_add(1, std::memory_order_release);
    ipc::FutexWake(&c->done_word, INT_MAX);
  }
}

LockstepControl* LockstepClock::control() const noexcept {
  return reinterpret_cast<LockstepControl*>(segment_.body());
}

int64_t LockstepClock::Now() const noexcept { return control()->now_ns.load(std::memory_order_acquire); }

WaitStatus LockstepClock::WaitUntil(int64_t due) noexcept {
  LockstepControl* c = control();
  LockstepParticipant& p = c->participants[slot_];
  p.next_due_ns.store(due, std::memory_order_release);  // SYNC POINT: tells the master the last cycle is done
  c->done_word.fetch_add(1, std::memory_order_release);
  ipc::FutexWake(&c->done_word, INT_MAX);
  for (;;) {
    if (StopRequested().load(std::memory_order_relaxed)) return WaitStatus::kInterrupted;
    // Load the futex word before the condition so a change between the check and the sleep is not missed.
    const uint32_t word = c->turn_word.load(std::memory_order_acquire);
    if (p.state.load(std::memory_order_acquire) == detail::kEvicted) {
      // Re-join at the next instant; the caller counts the eviction and re-phases its loop.
      p.next_due_ns.store(INT64_MAX, std::memory_order_release);
      p.state.store(detail::kActive, std::memory_order_release);
      return WaitStatus::kEvicted;
    }
    if (c->stopped.load(std::memory_order_acquire) != 0) return WaitStatus::kStopped;
    // No master yet: the segment may have been created by a participant, zero-filled, which reads as "time 0,
    // rank 0's turn" — a rank-0 participant would run its first cycle before time started (before the stack was
    // armed, before the master published the state of instant 0), and a run's start would depend on which process
    // came up first. The master publishes master_pid last (release) once now_ns and turn_rank are initialised.
    if (c->master_pid.load(std::memory_order_acquire) == 0) {
      ipc::FutexWait(&c->turn_word, word, kParticipantPollNs);
      continue;
    }
    const int64_t now = c->now_ns.load(std::memory_order_acquire);
    if (now >= due && c->turn_rank.load(std::memory_order_acquire) == rank_) {
      p.cycles.fetch_add(1, std::memory_order_relaxed);
      return WaitStatus::kOk;
    }
    ipc::FutexWait(&c->turn_word, word, kParticipantPollNs);
  }
}

// --------------------------------------------------------------------------------------------------- master

LockstepMaster::LockstepMaster(const std::string& stack, int64_t start_ns, int64_t evict_after_ns)
    : segment_(ipc::SharedSegment::OpenOrCreate(stack, LockstepClockSpec())), evict_after_ns_(evict_after_ns) {
  segment_.ClaimWriter();  // one master per stack
  LockstepControl* c = control();
  c->turn_rank.store(-1, std::memory_order_relaxed);
  c->waiting_on.store(-1, std::memory_order_relaxed);
  c->now_ns.store(start_ns, std::memory_order_relaxed);
  c->stopped.store(0, std::memory_order_relaxed);
  // SYNC POINT: participants run no cycle before they see master_pid (lockstep_clock.hpp); everything above first.
  c->master_pid.store(static_cast<int32_t>(::getpid()), std::memory_order_release);
  c->turn_word.fetch_add(1, std::memory_order_release);
  ipc::FutexWake(&c->turn_word, INT_MAX);
}

LockstepMaster::~LockstepMaster() { Stop(); }

void LockstepMaster::Stop() noexcept {
  LockstepControl* c = control();
  c->stopped.store(1, std::memory_order_release);
  c->turn_word.fetch_add(1, std::memory_order_release);
  ipc::FutexWake(&c->turn_word, INT_MAX);
}

LockstepControl* LockstepMaster::control() const noexcept {
  return reinterpret_cast<LockstepControl*>(segment_.body());
}

int64_t LockstepMaster::Now() const noexcept { return control()->now_ns.load(std::memory_order_acquire); }

bool LockstepMaster::AdvanceTo(int64_t t) noexcept {
  LockstepControl* c = control();
  c->now_ns.store(t, std::memory_order_release);
  c->advances.fetch_add(1, std::memory_order_relaxed);
  auto pending_of_rank = [&](int r) -> int {
    for (int i = 0; i < kMaxParticipants; ++i) {
      const LockstepParticipant& p = c->participants[i];
      if (p.state.load(std::memory_order_acquire) == detail::kActive && p.rank == r &&
          p.next_due_ns.load(std::memory_order_acquire) <= t)
        return i;
    }
    return -1;
  };
  for (int r = 0; r <= kMaxRank; ++r) {
    if (pending_of_rank(r) < 0) continue;
    c->turn_rank.store(r, std::memory_order_release);
    c->turn_word.fetch_add(1, std::memory_order_release);  // SYNC POINT: now/turn before the wake
    ipc::FutexWake(&c->turn_word, INT_MAX);
    const int64_t wait_start = MonotonicNowNs();
    for (;;) {
      const uint32_t word = c->done_word.load(std::memory_order_acquire);
      const int pending = pending_of_rank(r);
      if (pending < 0) break;
      c->waiting_on.store(pending, std::memory_order_relaxed);
      if (StopRequested().load(std::memory_order_relaxed)) return false;
      ipc::FutexWait(&c->done_word, word, kMasterPollNs);
      LockstepParticipant& p = c->participants[pending];
      if (p.next_due_ns.load(std::memory_order_acquire) > t) continue;
      if (!ipc::ProcessRunning(p.pid.load(std::memory_order_acquire),
                               p.start_time.load(std::memory_order_acquire))) {
        p.state.store(detail::kFree, std::memory_order_release);  // died mid-cycle: drop it
      } else if (MonotonicNowNs() - wait_start > evict_after_ns_) {
        p.state.store(detail::kEvicted, std::memory_order_release);  // stalled (SIGSTOP, hang): go on without it
        c->evictions.fetch_add(1, std::memory_order_relaxed);
      }
    }
  }
  c->turn_rank.store(-1, std::memory_order_release);
  c->waiting_on.store(-1, std::memory_order_relaxed);
  return true;
}

bool LockstepMaster::WaitForParticipants(int count, int64_t timeout_ns) const {
  const int64_t deadline = MonotonicNowNs() + timeout_ns;
  for (;;) {
    int active = 0;
    for (const auto& p : control()->participants)
      if (p.state.load(std::memory_order_acquire) == detail::kActive) ++active;
    if (active >= count) return true;
    if (MonotonicNowNs() > deadline || StopRequested().load()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

bool LockstepMaster::WaitForParked(int64_t timeout_ns, std::string* not_parked) const {
  const int64_t deadline = MonotonicNowNs() + timeout_ns;
  for (;;) {
    std::string missing;
    for (const auto& p : control()->participants)
      if (p.state.load(std::memory_order_acquire) == detail::kActive &&
          p.next_due_ns.load(std::memory_order_acquire) == INT64_MAX)
        missing += (missing.empty() ? "" : ", ") + std::string(p.name, strnlen(p.name, sizeof(p.name)));
    if (missing.empty()) return true;
    if (MonotonicNowNs() > deadline || StopRequested().load()) {
      if (not_parked) *not_parked = missing;
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

namespace {
std::vector<ParticipantInfo> Collect(const LockstepControl* c) {
  std::vector<ParticipantInfo> out;
  for (int i = 0; i < kMaxParticipants; ++i) {
    const LockstepParticipant& p = c->participants[i];
    const uint32_t st = p.state.load(std::memory_order_acquire);
    if (st != detail::kActive && st != detail::kEvicted) continue;
    out.push_back(ParticipantInfo{i, std::string(p.name, strnlen(p.name, sizeof(p.name))),
                                  p.pid.load(std::memory_order_relaxed), p.rank, p.period_ns,
                                  p.next_due_ns.load(std::memory_order_relaxed),
                                  p.cycles.load(std::memory_order_relaxed), st == detail::kEvicted});
  }
  return out;
}
}  // namespace

std::vector<ParticipantInfo> LockstepMaster::Participants() const { return Collect(control()); }

uint64_t LockstepMaster::evictions() const noexcept {
  return control()->evictions.load(std::memory_order_relaxed);
}

uint64_t LockstepMaster::CyclesOf(const std::string& name) const {
  for (const auto& p : Participants())
    if (p.name == name) return p.cycles;
  return 0;
}

std::vector<ParticipantInfo> InspectLockstepClock(const std::string& stack, int64_t* now_ns, int32_t* master_pid,
                                                  int32_t* waiting_on) {
  bool exists = false;
  for (const auto& ch : ipc::ListChannels(stack)) exists |= ch == "clock";
  if (!exists) return {};
  ipc::SharedSegment seg = ipc::SharedSegment::OpenOrCreate(stack, LockstepClockSpec());
  const auto* c = reinterpret_cast<const LockstepControl*>(seg.body());
  if (now_ns) *now_ns = c->now_ns.load();
  if (master_pid) *master_pid = c->master_pid.load();
  if (waiting_on) *waiting_on = c->waiting_on.load();
  return Collect(c);
}

}  // namespace locomanip::runtime
