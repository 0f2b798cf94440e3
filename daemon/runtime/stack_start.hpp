// Start-up synchronisation of a lockstep run. Simulated time must start at the same point in every run for
// the run to be deterministic: after every participant has registered, after the supervisor has armed the
// stack (the drivers pass controller commands only when ARMED/RUNNING, and arming happens on the supervisor's
// wall clock), and once every participant waits for its first cycle. Clock masters (the simulator,
// locomanip-clock) call these before their first AdvanceTo.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

namespace locomanip::runtime {

class LockstepMaster;

// Waits (wall time) until the stack's supervisor status says ARMED or RUNNING. `idle` is called about every 10 ms
// while waiting (publish health, keep heartbeats alive). Returns false on timeout or stop request.
bool WaitForStackArmed(const std::string& stack, int64_t timeout_ns, const std::function<void()>& idle);

// Waits (wall time, at most timeout_ns) until every registered participant is parked in its first WaitUntil
// (LockstepMaster::WaitForParked): a process declares itself ready just before its loop, and one descheduled
// in between would otherwise begin on a later grid instant. Logs a warning naming the ones that never parked
// (time then starts without waiting for them, as before). Returns whether all parked.
bool WaitForParkedParticipants(const LockstepMaster& master, int64_t timeout_ns = 10'000'000'000LL);

}  // namespace locomanip::runtime
