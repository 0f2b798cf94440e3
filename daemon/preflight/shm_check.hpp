// POSIX shared memory for the stack's channels ("shm"): the directory (/dev/shm) exists, a probe segment of
// the stack's name (locomanip.<stack>.preflight-<pid>, never a channel name) can be created, sized, mapped,
// written and unlinked, as ipc/segment.hpp does with shm_open, and the file system has room for the stack's
// segments.
//
// The room needed is a rough upper bound: (7 segments of the supervisor + 2 per process (health, log) + 8
// data channels) × 64 KiB. The largest segment today is a log ring (37 KB); a whole simulation stack takes
// about 0.5 MB.
#pragma once

#include <cstdint>

#include "daemon/preflight/deployment_facts.hpp"
#include "daemon/preflight/environment.hpp"
#include "daemon/preflight/finding.hpp"

namespace locomanip::preflight {

inline constexpr uint64_t kSegmentBoundBytes = 64 * 1024;
uint64_t StackSegmentsBoundBytes(std::size_t process_count);

Finding CheckSharedMemory(const DeploymentFacts& facts, const Environment& env);

}  // namespace locomanip::preflight
