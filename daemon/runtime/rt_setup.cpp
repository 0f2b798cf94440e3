#include "daemon/runtime/rt_setup.hpp"

#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>

#include <cerrno>
#include <cstring>

namespace locomanip::runtime {
namespace {
constexpr const char* kHint = " (see systemd/README.md: LimitRTPRIO, LimitMEMLOCK, CPUAffinity; run as root or "
                              "grant CAP_SYS_NICE / CAP_IPC_LOCK)";
}

RtResult LockMemory() {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) return {true, "lock_memory", "mlockall(MCL_CURRENT|MCL_FUTURE) done"};
  return {false, "lock_memory", std::string("mlockall failed: ") + std::strerror(errno) + kHint};
}

RtResult SetSchedFifo(int priority) {
  const std::string setting = "sched_fifo_priority=" + std::to_string(priority);
  if (priority < 1 || priority > 99) return {false, setting, "priority must be 1..99"};
  sched_param p{};
  p.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
  if (rc == 0) return {true, setting, "SCHED_FIFO set"};
  return {false, setting, std::string("pthread_setschedparam(SCHED_FIFO) failed: ") + std::strerror(rc) + kHint};
}

RtResult SetAffinity(const std::vector<int>& cpus) {
  std::string setting = "cpus=";
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int c : cpus) {
    setting += std::to_string(c) + ",";
    if (c < 0 || c >= CPU_SETSIZE) return {false, setting, "cpu index out of range"};
    CPU_SET(c, &set);
  }
  if (!cpus.empty()) setting.pop_back();
  const int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
  if (rc == 0) return {true, setting, "affinity set"};
  return {false, setting, std::string("pthread_setaffinity_np failed: ") + std::strerror(rc) +
                              " (does this machine have those CPUs?)"};
}

RtResult SetTimerSlack(int64_t slack_ns) {
  const std::string setting = "timer_slack_ns=" + std::to_string(slack_ns);
  if (prctl(PR_SET_TIMERSLACK, static_cast<unsigned long>(slack_ns), 0, 0, 0) == 0)
    return {true, setting, "timer slack set"};
  return {false, setting, std::string("prctl(PR_SET_TIMERSLACK) failed: ") + std::strerror(errno)};
}

// Built with AddressSanitizer or ThreadSanitizer (tools/test.sh --sanitize): their allocator replaces glibc's, and
// its mallopt always fails, so keep_heap has nothing to act on.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitizerOwnsTheHeap = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
constexpr bool kSanitizerOwnsTheHeap = true;
#else
constexpr bool kSanitizerOwnsTheHeap = false;
#endif
#else
constexpr bool kSanitizerOwnsTheHeap = false;
#endif

RtResult KeepHeap() {
  if (kSanitizerOwnsTheHeap) return {true, "keep_heap", "not applicable: a sanitizer's allocator owns the heap"};
  // platform.md: page faults are expensive on this VM; keeping freed heap in the process (as RT processes do with
  // mlockall) cut an Ipopt solve's median by a third. Same effect as the GLIBC_TUNABLES it lists.
  const bool ok = mallopt(M_MMAP_THRESHOLD, 1 << 30) == 1 && mallopt(M_TRIM_THRESHOLD, -1) == 1;
  return {ok, "keep_heap", ok ? "malloc keeps freed memory (no trim, no mmap for large blocks)" : "mallopt failed"};
}

std::vector<RtResult> ApplyRealtime(const RtSettings& s) {
  std::vector<RtResult> out;
  if (s.keep_heap) out.push_back(KeepHeap());
  if (s.lock_memory) out.push_back(LockMemory());
  if (!s.cpus.empty()) out.push_back(SetAffinity(s.cpus));
  if (s.timer_slack_ns >= 0) out.push_back(SetTimerSlack(s.timer_slack_ns));
  if (s.fifo_priority > 0) out.push_back(SetSchedFifo(s.fifo_priority));
  return out;
}

}  // namespace locomanip::runtime
