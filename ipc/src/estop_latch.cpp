#include "ipc/estop_latch.hpp"

#include <unistd.h>

#include <ctime>

#include "ipc/message.hpp"

namespace locomanip::ipc {

const char* ToString(EStopSource s) noexcept {
  switch (s) {
    case EStopSource::kNone:
      return "none";
    case EStopSource::kCli:
      return "locomanip damp";
    case EStopSource::kJoystick:
      return "joystick";
    case EStopSource::kRemote:
      return "Go2 remote";
    case EStopSource::kSupervisor:
      return "supervisor";
    case EStopSource::kTest:
      return "test";
  }
  return "?";
}

SegmentSpec EStopLatchSpec() {
  const uint64_t hash = Fnv1aU64(sizeof(EStopLatchBody), Fnv1a("locomanip.EStopLatch/1"));
  return SegmentSpec{"estop",
                     SegmentKind::kLatch,
                     hash,
                     static_cast<uint32_t>(sizeof(EStopLatchBody)),
                     1,
                     sizeof(SegmentHeader) + sizeof(EStopLatchBody),
                     "locomanip.EStopLatch"};
}

EStopLatch::EStopLatch(const std::string& stack)
    : segment_(SharedSegment::OpenOrCreate(stack, EStopLatchSpec())) {}

void EStopLatch::Engage(EStopSource source) noexcept {
  EStopLatchBody* b = body();
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  b->source.store(static_cast<uint32_t>(source), std::memory_order_relaxed);
  b->engaged_by_pid.store(static_cast<int32_t>(::getpid()), std::memory_order_relaxed);
  b->engaged_at_ns.store(static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec,
                         std::memory_order_relaxed);
  b->engages.fetch_add(1, std::memory_order_relaxed);
  // SYNC POINT: who and when before the word itself.
  b->engaged.store(1, std::memory_order_release);
}

void EStopLatch::Release() noexcept {
  body()->releases.fetch_add(1, std::memory_order_relaxed);
  body()->engaged.store(0, std::memory_order_release);
}

}  // namespace locomanip::ipc
