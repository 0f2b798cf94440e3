#include "daemon/preflight/shm_check.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace locomanip::preflight {
namespace {

// supervisor.status, supervisor.processes, supervisor.requests, estop, clock, health.supervisor,
// log.supervisor.
constexpr uint64_t kSupervisorSegments = 7;
// go2.state, go2.command, arm.state, arm.command, estimate, nmpc.plan, reference, sim.truth.
constexpr uint64_t kDataChannels = 8;
constexpr std::size_t kProbeBytes = 4096;

std::string Mib(uint64_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
  return buf;
}

std::string ModeText(mode_t mode) {
  char m[8];
  std::snprintf(m, sizeof(m), "%o", static_cast<unsigned>(mode & 07777));
  return m;
}

// Creates, sizes, maps, writes and unlinks `path`; "" on success, else what failed.
std::string Probe(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0600);
  if (fd < 0) return "creating " + path + " failed: " + std::strerror(errno);
  std::string error;
  if (::ftruncate(fd, kProbeBytes) != 0) {
    error = "ftruncate of " + path + " failed: " + std::strerror(errno);
  } else {
    void* p = ::mmap(nullptr, kProbeBytes, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    if (p == MAP_FAILED) {
      error = "mmap of " + path + " failed: " + std::strerror(errno);
    } else {
      static_cast<volatile char*>(p)[0] = 1;
      ::munmap(p, kProbeBytes);
    }
  }
  ::close(fd);
  // A supervisor reclaiming the stack's stale segments at that moment may have removed it already.
  if (::unlink(path.c_str()) != 0 && errno != ENOENT && error.empty())
    error = "unlink of " + path + " failed: " + std::strerror(errno);
  return error;
}

}  // namespace

uint64_t StackSegmentsBoundBytes(std::size_t process_count) {
  return (kSupervisorSegments + 2 * static_cast<uint64_t>(process_count) + kDataChannels) *
         kSegmentBoundBytes;
}

Finding CheckSharedMemory(const DeploymentFacts& f, const Environment& env) {
  Finding r{"shm"};
  const std::string& dir = env.shm_dir;
  struct stat st {};
  const int stat_rc = ::stat(dir.c_str(), &st);
  if (stat_rc != 0 || !S_ISDIR(st.st_mode)) {
    r.status = Status::kProblem;
    r.detail =
        dir + (stat_rc != 0 ? std::string(": ") + std::strerror(errno) : std::string(" is not a directory")) +
        ": no POSIX shared memory for the stack's channels";
    r.fix = "mount it: `mount -t tmpfs -o mode=1777,nosuid,nodev tmpfs " + dir +
            "` (an /etc/fstab line makes it permanent)";
    return r;
  }
  const std::string probe = dir + "/locomanip." + f.stack + ".preflight-" + std::to_string(::getpid());
  if (const std::string error = Probe(probe); !error.empty()) {
    r.status = Status::kProblem;
    r.detail =
        error + " (uid " + std::to_string(::geteuid()) + ", " + dir + " mode " + ModeText(st.st_mode) + ")";
    r.fix = "the stack must be able to create segments in " + dir + ": `chmod 1777 " + dir +
            "` (its usual mode), or run the stack as a user that may write there; a unit must not make it "
            "read-only "
            "(no ProtectSystem=strict without ReadWritePaths=" +
            dir + ")";
    return r;
  }
  uint64_t free_bytes = 0;
  if (!env.free_bytes(dir, &free_bytes)) {
    r.status = Status::kCannotCheck;
    r.detail = "probe segment " + probe + " created, mapped and removed, but statvfs(" + dir +
               ") failed: " + std::strerror(errno);
    return r;
  }
  const uint64_t need = StackSegmentsBoundBytes(f.process_count);
  const std::string sizes = Mib(free_bytes) + " free, stack '" + f.stack + "' needs at most " + Mib(need) +
                            " (" + std::to_string(kSupervisorSegments + 2 * f.process_count + kDataChannels) +
                            " segments of at most 64 KiB for " + std::to_string(f.process_count) +
                            " processes)";
  if (free_bytes < need) {
    r.status = Status::kProblem;
    r.detail = dir + ": " + sizes;
    r.fix = "free space: remove stale segments (`ls -l " + dir +
            "/locomanip.*`; a supervisor reclaims its own "
            "stack's at start) or enlarge the tmpfs: `mount -o remount,size=1G " +
            dir + "`";
    return r;
  }
  r.detail = dir + " writable (probe segment created, mapped, removed); " + sizes;
  return r;
}

}  // namespace locomanip::preflight
