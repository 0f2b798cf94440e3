#include "ipc/segment.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <thread>

namespace locomanip::ipc {
namespace {

std::string Hex(uint64_t v) {
  std::ostringstream os;
  os << "0x" << std::hex << v;
  return os.str();
}

std::string Errno(const char* what, int err) { return std::string(what) + ": " + std::strerror(err); }

// Waits (bounded) for a concurrent creator to finish writing the header.
bool WaitInitialised(SegmentHeader* h) {
  for (int i = 0; i < 2000; ++i) {
    if (h->initialised.load(std::memory_order_acquire) == 1) return true;
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  return false;
}

void Validate(const SegmentHeader* h, const SegmentSpec& spec, const std::string& path) {
  auto refuse = [&](const std::string& field, const std::string& expected, const std::string& found) {
    throw Error("refusing to attach shared-memory segment " + path + " (channel '" + spec.channel + "'): " + field +
                " mismatch, expected " + expected + ", found " + found +
                ". A process built from another version of the message layouts created it; stop the stack "
                "and restart it with one build, or remove the stale segment.");
  };
  if (h->magic != kSegmentMagic) refuse("magic", Hex(kSegmentMagic), Hex(h->magic));
  if (h->abi_version != kIpcAbiVersion)
    refuse("ipc ABI version", std::to_string(kIpcAbiVersion), std::to_string(h->abi_version));
  if (h->kind != spec.kind) refuse("channel kind", ToString(spec.kind), ToString(h->kind));
  if (h->layout_hash != spec.layout_hash) {
    std::string found_name(h->type_name, strnlen(h->type_name, sizeof(h->type_name)));
    refuse("message layout", spec.type_name + " " + Hex(spec.layout_hash), found_name + " " + Hex(h->layout_hash));
  }
  if (h->message_size != spec.message_size)
    refuse("message size", std::to_string(spec.message_size), std::to_string(h->message_size));
  if (h->capacity != spec.capacity) refuse("capacity", std::to_string(spec.capacity), std::to_string(h->capacity));
  if (h->total_size != spec.total_size)
    refuse("segment size", std::to_string(spec.total_size), std::to_string(h->total_size));
}

}  // namespace

const char* ToString(SegmentKind kind) noexcept {
  switch (kind) {
    case SegmentKind::kLatest: return "latest-value";
    case SegmentKind::kRing: return "ring";
    case SegmentKind::kMailbox: return "mailbox";
    case SegmentKind::kClock: return "clock";
    case SegmentKind::kLatch:
      return "latch";
  }
  return "unknown";
}

std::string DefaultStackName() {
  const char* env = std::getenv("LOCOMANIP_STACK");
  return (env != nullptr && *env != '\0') ? std::string(env) : std::string("main");
}

std::string SegmentPath(const std::string& stack, const std::string& channel) {
  return "/locomanip." + stack + "." + channel;
}

bool ProcessAlive(int32_t pid) noexcept {
  if (pid <= 0) return false;
  return ::kill(pid, 0) == 0 || errno == EPERM;
}

namespace {

// /proc/<pid>/stat: "pid (comm) S ppid ...", the state after the last ')', the start time its 20th field
// after it (field 22 of the line). False when there is no such file (no /proc, or no such process).
bool ReadProcStat(int32_t pid, char* state, uint64_t* start_time) noexcept {
  char path[64];
  std::snprintf(path, sizeof(path), "/proc/%d/stat", pid);
  const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  char buf[512];
  const ssize_t n = ::read(fd, buf, sizeof(buf) - 1);
  ::close(fd);
  if (n <= 0) return false;
  buf[n] = '\0';
  const char* p = std::strrchr(buf, ')');
  if (p == nullptr || p[1] != ' ') return false;
  *state = p[2];
  *start_time = 0;
  p += 2;  // the state field (field 3)
  for (int field = 3; field < 22 && p != nullptr; ++field) {
    p = std::strchr(p, ' ');
    if (p != nullptr) ++p;
  }
  if (p != nullptr) *start_time = std::strtoull(p, nullptr, 10);
  return true;
}

}  // namespace

bool ProcessRunning(int32_t pid, uint64_t start_time) noexcept {
  if (!ProcessAlive(pid)) return false;
  char state = 0;
  uint64_t started = 0;
  if (!ReadProcStat(pid, &state, &started)) return true;  // no /proc: trust kill()
  if (state == 'Z' || state == 'X') return false;
  return start_time == 0 || started == 0 || started == start_time;
}

uint64_t ProcessStartTime(int32_t pid) noexcept {
  char state = 0;
  uint64_t started = 0;
  return ReadProcStat(pid, &state, &started) ? started : 0;
}

uint64_t SelfStartTime() noexcept {
  // Cached per pid: a child forked without exec inherits the cache, and must not claim a channel with its
  // parent's start time (a reader would then take the parent, alive, for the writer, and the child's own
  // restart for a second writer).
  static std::atomic<int32_t> cached_pid{0};
  static std::atomic<uint64_t> cached{0};
  const int32_t pid = static_cast<int32_t>(::getpid());
  if (cached_pid.load(std::memory_order_acquire) == pid) return cached.load(std::memory_order_relaxed);
  const uint64_t started = ProcessStartTime(pid);
  cached.store(started, std::memory_order_relaxed);
  cached_pid.store(pid, std::memory_order_release);
  return started;
}

SharedSegment SharedSegment::OpenOrCreate(const std::string& stack, const SegmentSpec& spec) {
  if (spec.total_size < sizeof(SegmentHeader)) throw Error("segment spec for '" + spec.channel + "' is too small");
  SharedSegment seg;
  seg.path_ = SegmentPath(stack, spec.channel);
  const std::size_t size = spec.total_size;

  bool created = false;
  int fd = ::shm_open(seg.path_.c_str(), O_RDWR | O_CREAT | O_EXCL, 0660);
  if (fd >= 0) {
    created = true;
    if (::ftruncate(fd, static_cast<off_t>(size)) != 0) {
      int err = errno;
      ::close(fd);
      ::shm_unlink(seg.path_.c_str());
      throw Error(Errno(("ftruncate " + seg.path_).c_str(), err));
    }
  } else if (errno == EEXIST) {
    fd = ::shm_open(seg.path_.c_str(), O_RDWR, 0660);
    if (fd < 0) throw Error(Errno(("shm_open " + seg.path_).c_str(), errno));
    struct stat st{};
    if (::fstat(fd, &st) != 0 || static_cast<std::size_t>(st.st_size) < sizeof(SegmentHeader)) {
      // A creator may be between shm_open and ftruncate: give it a moment before calling the file corrupt.
      for (int i = 0; i < 200 && static_cast<std::size_t>(st.st_size) < sizeof(SegmentHeader); ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        ::fstat(fd, &st);
      }
      if (static_cast<std::size_t>(st.st_size) < sizeof(SegmentHeader)) {
        ::close(fd);
        throw Error("shared-memory segment " + seg.path_ + " is truncated (" + std::to_string(st.st_size) +
                    " bytes); remove it or restart the stack, which reclaims stale segments");
      }
    }
    if (static_cast<std::size_t>(st.st_size) != size) {
      // Map only the header to produce a precise message.
      void* p = ::mmap(nullptr, sizeof(SegmentHeader), PROT_READ, MAP_SHARED, fd, 0);
      ::close(fd);
      if (p == MAP_FAILED) throw Error(Errno(("mmap " + seg.path_).c_str(), errno));
      SegmentHeader copy;
      std::memcpy(static_cast<void*>(&copy), p, sizeof(copy));
      ::munmap(p, sizeof(SegmentHeader));
      Validate(&copy, spec, seg.path_);
      throw Error("shared-memory segment " + seg.path_ + " has " + std::to_string(st.st_size) +
                  " bytes, expected " + std::to_string(size));
    }
  } else {
    throw Error(Errno(("shm_open " + seg.path_).c_str(), errno));
  }

  void* base = ::mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  int map_err = errno;
  ::close(fd);
  if (base == MAP_FAILED) throw Error(Errno(("mmap " + seg.path_).c_str(), map_err));
  seg.base_ = base;
  seg.size_ = size;

  SegmentHeader* h = seg.header();
  if (created) {
    // ftruncate zero-fills: every atomic starts at 0. Write the description, then publish `initialised`.
    h->magic = kSegmentMagic;
    h->abi_version = kIpcAbiVersion;
    h->kind = spec.kind;
    h->layout_hash = spec.layout_hash;
    h->message_size = spec.message_size;
    h->capacity = spec.capacity;
    h->total_size = size;
    std::strncpy(h->type_name, spec.type_name.c_str(), sizeof(h->type_name) - 1);
    h->created_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                        std::chrono::system_clock::now().time_since_epoch())
                        .count();
    h->initialised.store(1, std::memory_order_release);  // SYNC POINT: header fields before the flag
  } else if (!WaitInitialised(h)) {
    throw Error("shared-memory segment " + seg.path_ +
                " was never initialised (its creator died while creating it); restart the stack to reclaim it");
  }
  Validate(h, spec, seg.path_);
  return seg;
}

SharedSegment::~SharedSegment() {
  if (base_ != nullptr) {
    if (is_writer_) ReleaseWriter();
    ::munmap(base_, size_);
  }
}

SharedSegment::SharedSegment(SharedSegment&& other) noexcept { *this = std::move(other); }

SharedSegment& SharedSegment::operator=(SharedSegment&& other) noexcept {
  if (this != &other) {
    if (base_ != nullptr) {
      if (is_writer_) ReleaseWriter();
      ::munmap(base_, size_);
    }
    base_ = other.base_;
    size_ = other.size_;
    path_ = std::move(other.path_);
    is_writer_ = other.is_writer_;
    other.base_ = nullptr;
    other.size_ = 0;
    other.is_writer_ = false;
  }
  return *this;
}

namespace {

// The holder of a segment is running as the process that claimed it. A start time that does not match may
// also be a claim in progress (its pid is stored first, its start time right after): look again a moment
// later.
bool HolderRunning(const SegmentHeader* h, int32_t holder) noexcept {
  for (int look = 0; look < 2; ++look) {
    const uint64_t start = h->writer_start_time.load(std::memory_order_acquire);
    if (ProcessRunning(holder, start)) return true;
    if (!ProcessRunning(holder)) return false;  // gone or a zombie whatever its start time
    if (look == 0) ::usleep(2000);
  }
  return false;
}

}  // namespace

void SharedSegment::ClaimWriter() {
  SegmentHeader* h = header();
  const int32_t me = static_cast<int32_t>(::getpid());
  int32_t holder = h->writer_pid.load(std::memory_order_acquire);
  for (;;) {
    if (holder == me)
      throw Error("channel " + path_ + " already has a writer in this process (pid " + std::to_string(me) +
                  "); each channel has exactly one writer");
    if (holder != 0 && HolderRunning(h, holder)) {
      throw Error("channel " + path_ + " already has a live writer (pid " + std::to_string(holder) +
                  "); each channel has exactly one writer");
    }
    if (h->writer_pid.compare_exchange_weak(holder, me, std::memory_order_acq_rel)) break;
  }
  h->writer_start_time.store(SelfStartTime(), std::memory_order_release);
  h->writer_epoch.fetch_add(1, std::memory_order_acq_rel);
  is_writer_ = true;
}

void SharedSegment::ReleaseWriter() noexcept {
  if (!is_writer_ || base_ == nullptr) return;
  int32_t me = static_cast<int32_t>(::getpid());
  header()->writer_pid.compare_exchange_strong(me, 0, std::memory_order_acq_rel);
  is_writer_ = false;
}

std::vector<std::string> ListChannels(const std::string& stack) {
  std::vector<std::string> out;
  const std::string prefix = "locomanip." + stack + ".";
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/dev/shm", ec)) {
    std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) == 0) out.push_back(name.substr(prefix.size()));
  }
  return out;
}

int UnlinkStack(const std::string& stack) {
  int n = 0;
  for (const auto& channel : ListChannels(stack)) {
    if (::shm_unlink(SegmentPath(stack, channel).c_str()) == 0) ++n;
  }
  return n;
}

int ReclaimStaleSegments(const std::string& stack) {
  int n = 0;
  for (const auto& channel : ListChannels(stack)) {
    const std::string path = SegmentPath(stack, channel);
    int fd = ::shm_open(path.c_str(), O_RDONLY, 0);
    if (fd < 0) continue;
    struct stat st{};
    bool stale = ::fstat(fd, &st) != 0 || static_cast<std::size_t>(st.st_size) < sizeof(SegmentHeader);
    if (!stale) {
      void* p = ::mmap(nullptr, sizeof(SegmentHeader), PROT_READ, MAP_SHARED, fd, 0);
      if (p == MAP_FAILED) {
        stale = true;
      } else {
        const auto* h = static_cast<const SegmentHeader*>(p);
        const bool readable = h->magic == kSegmentMagic && h->initialised.load(std::memory_order_acquire) == 1;
        const int32_t writer = readable ? h->writer_pid.load(std::memory_order_acquire) : 0;
        stale = writer == 0 || !HolderRunning(h, writer);
        ::munmap(p, sizeof(SegmentHeader));
      }
    }
    ::close(fd);
    if (stale && ::shm_unlink(path.c_str()) == 0) ++n;
  }
  return n;
}

}  // namespace locomanip::ipc
