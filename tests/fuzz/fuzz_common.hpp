// Shared helpers of the libFuzzer targets (tests/fuzz/README.md).
//
// FUZZ_CHECK(cond, fmt, ...) is the property check: on failure it prints the property and the values, then
// aborts, which libFuzzer reports as a crash and saves the input under the artifact prefix.
#pragma once

#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#define FUZZ_CHECK(cond, ...)                                                             \
  do {                                                                                    \
    if (!(cond)) {                                                                        \
      std::fprintf(stderr, "\nFUZZ PROPERTY VIOLATED at %s:%d: %s\n  ", __FILE__, __LINE__, \
                   #cond);                                                                \
      std::fprintf(stderr, __VA_ARGS__);                                                  \
      std::fprintf(stderr, "\n");                                                         \
      std::abort();                                                                       \
    }                                                                                     \
  } while (false)

namespace locomanip::fuzz {

// True unless LOCOMANIP_FUZZ_STRICT_ERRORS=0: the YAML targets abort on an exception that is a std::exception but
// not the documented config::ConfigError (a contract finding, not a crash).
inline bool StrictErrors() {
  static const bool strict = [] {
    const char* v = std::getenv("LOCOMANIP_FUZZ_STRICT_ERRORS");
    return v == nullptr || v[0] != '0';  // strict unless LOCOMANIP_FUZZ_STRICT_ERRORS=0
  }();
  return strict;
}

// A file in memory (memfd) whose path (/proc/self/fd/N) can be handed to code that opens files by name.
// Created once per process; Write() replaces the contents for each input.
class MemFile {
 public:
  explicit MemFile(const char* name) {
    fd_ = ::memfd_create(name, MFD_CLOEXEC);
    if (fd_ < 0) {
      std::perror("memfd_create");
      std::abort();
    }
    path_ = "/proc/self/fd/" + std::to_string(fd_);
  }
  ~MemFile() { ::close(fd_); }
  MemFile(const MemFile&) = delete;
  MemFile& operator=(const MemFile&) = delete;

  const std::string& path() const { return path_; }

  void Write(const uint8_t* data, size_t size) {
    if (::ftruncate(fd_, 0) != 0) std::abort();
    size_t done = 0;
    while (done < size) {
      const ssize_t w = ::pwrite(fd_, data + done, size - done, static_cast<off_t>(done));
      if (w <= 0) std::abort();
      done += static_cast<size_t>(w);
    }
  }

 private:
  int fd_ = -1;
  std::string path_;
};

}  // namespace locomanip::fuzz
