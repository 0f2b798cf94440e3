// A named POSIX shared-memory segment with a self-describing header.
//
// Segment names are "/locomanip.<stack>.<channel>" (files under /dev/shm). Whoever comes first — writer or
// reader — creates and initialises the segment, so processes can start in any order; the others attach after
// checking the header: magic, ABI version, channel kind, layout hash of the message type, sizes. A mismatch
// is refused with a message naming the segment and the expected vs found values. Writers claim the segment
// (one live writer at a time, in any process, enforced with a CAS on writer_pid); a writer whose process no
// longer runs as the one that claimed (gone, a zombie, or its pid reused: the start time differs) has its
// claim taken over, which is how a restarted writer resumes a channel and how stale segments from a crash are
// reclaimed. Setup-time code: these functions allocate, make system calls and throw ipc::Error.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace locomanip::ipc {

inline constexpr uint64_t kSegmentMagic = 0x50494e414d4f434cull;  // "LOCOMANIP" little-endian, truncated to 8 bytes
inline constexpr uint32_t kIpcAbiVersion = 2;                     // bump when a channel algorithm changes
// Layout constant, not a correctness assumption: hot atomics sit on separate 64-byte lines to avoid false sharing
// on x86-64 and the Cortex-A cores of the Go2's computer. Correctness does not depend on it.
inline constexpr std::size_t kCacheLine = 64;

enum class SegmentKind : uint32_t { kLatest = 1, kRing = 2, kMailbox = 3, kClock = 4, kLatch = 5 };
const char* ToString(SegmentKind kind) noexcept;

// Rich setup-time error (the second of the three error channels).
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct alignas(kCacheLine) SegmentHeader {
  uint64_t magic;
  uint32_t abi_version;
  SegmentKind kind;
  uint64_t layout_hash;
  uint32_t message_size;
  uint32_t capacity;  // slots (latest: fixed ring of slots; ring: capacity)
  uint64_t total_size;
  char type_name[48];
  std::atomic<uint32_t> initialised;  // 0 while the creator is still writing the header, 1 after
  std::atomic<int32_t> writer_pid;    // 0 when no writer holds the segment
  std::atomic<uint32_t> writer_epoch; // +1 each time a writer claims the segment
  uint32_t reserved;
  int64_t created_ns;                 // CLOCK_REALTIME at creation, for `locomanip health`
  // The writer's start time (ProcessStartTime; 0 = unknown): with writer_pid, the writer's identity, so that
  // a reused pid does not make a dead writer look alive (ABI 2).
  std::atomic<uint64_t> writer_start_time;
};
static_assert(sizeof(SegmentHeader) == 128);

// What an attaching process expects to find.
struct SegmentSpec {
  std::string channel;  // e.g. "go2.state"
  SegmentKind kind;
  uint64_t layout_hash;
  uint32_t message_size;
  uint32_t capacity;
  std::size_t total_size;
  std::string type_name;
};

// Stack namespace: LOCOMANIP_STACK in the environment, else "main". Tests use their own to run in parallel.
std::string DefaultStackName();
std::string SegmentPath(const std::string& stack, const std::string& channel);  // "/locomanip.<stack>.<channel>"

// Owns one mapping. Move-only.
class SharedSegment {
 public:
  SharedSegment() = default;
  // Opens or creates `/locomanip.<stack>.<spec.channel>` and validates it. Throws Error on mismatch.
  static SharedSegment OpenOrCreate(const std::string& stack, const SegmentSpec& spec);
  ~SharedSegment();
  SharedSegment(SharedSegment&& other) noexcept;
  SharedSegment& operator=(SharedSegment&& other) noexcept;
  SharedSegment(const SharedSegment&) = delete;
  SharedSegment& operator=(const SharedSegment&) = delete;

  bool valid() const noexcept { return base_ != nullptr; }
  SegmentHeader* header() const noexcept { return static_cast<SegmentHeader*>(base_); }
  // Body after the header, aligned to kCacheLine.
  std::byte* body() const noexcept { return static_cast<std::byte*>(base_) + sizeof(SegmentHeader); }
  const std::string& path() const noexcept { return path_; }

  // Claims the single-writer role. Throws Error naming the live pid if another process holds it, or if this
  // process already does (a second writer object of one channel would break the seqlock just as well). A dead
  // holder is taken over: that is the restart path. Dead means gone, a zombie, or its pid now belongs to a
  // process started at another time (ProcessRunning with the recorded start time).
  void ClaimWriter();
  // Gives the role back (normal shutdown): readers then report "writer gone".
  void ReleaseWriter() noexcept;

 private:
  void* base_ = nullptr;
  std::size_t size_ = 0;
  std::string path_;
  bool is_writer_ = false;
};

// True when a process with this pid exists (kill(pid, 0) succeeds or fails with EPERM). One system call, so it
// is usable on a stale channel in a loop. A zombie (exited, not yet reaped) still counts as alive here.
// @concurrent, noexcept.
bool ProcessAlive(int32_t pid) noexcept;
// As ProcessAlive, but a zombie counts as dead, and so does a process whose start time is not `start_time`
// (the pid was reused after the process it names died) unless `start_time` is 0 (unknown). Reads
// /proc/<pid>/stat: not for real-time loops.
bool ProcessRunning(int32_t pid, uint64_t start_time = 0) noexcept;
// The start time of a process (/proc/<pid>/stat field 22, clock ticks after boot): with the pid, an identity
// no other process has while this one lives. 0 when unknown (no /proc). SelfStartTime() is this process's,
// cached.
uint64_t ProcessStartTime(int32_t pid) noexcept;
uint64_t SelfStartTime() noexcept;

// Segments of a stack currently in /dev/shm, as channel names.
std::vector<std::string> ListChannels(const std::string& stack);
// Removes every segment of the stack (normal stop of the whole stack). Returns how many were removed.
int UnlinkStack(const std::string& stack);
// Removes the segments of the stack that no live process writes: crash leftovers, corrupt headers, other ABIs.
// Called by the supervisor at start, before any child exists. Segments with a live writer are kept (another stack
// instance is running). Returns how many were removed.
int ReclaimStaleSegments(const std::string& stack);

}  // namespace locomanip::ipc
