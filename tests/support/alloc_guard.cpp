// Replaces the global operator new family and interposes the C allocator for every test binary that links
// locomanip_test_support, counting calls per thread (alloc_guard.hpp). The interposed C functions forward to
// glibc's __libc_* entry points, so nothing else changes; the executable's definitions take precedence over
// libc's for every shared library too (libddsc, libipopt, libmujoco).
//
// The counters are initial-exec TLS: a malloc made while a thread's dynamic TLS is being set up must not call
// back into the TLS allocator.
#include "alloc_guard.hpp"

#include <cerrno>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define LOCOMANIP_ALLOC_GUARD_C_LEVEL 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define LOCOMANIP_ALLOC_GUARD_C_LEVEL 0
#endif
#endif
#ifndef LOCOMANIP_ALLOC_GUARD_C_LEVEL
#define LOCOMANIP_ALLOC_GUARD_C_LEVEL 1
#endif

namespace {
__attribute__((tls_model("initial-exec"))) thread_local std::size_t t_cxx_allocations = 0;
__attribute__((tls_model("initial-exec"))) thread_local std::size_t t_c_allocations = 0;
}  // namespace

#if LOCOMANIP_ALLOC_GUARD_C_LEVEL
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void* __libc_valloc(std::size_t);
void* __libc_pvalloc(std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  ++t_c_allocations;
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  ++t_c_allocations;
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  ++t_c_allocations;
  return __libc_realloc(p, n);
}
void* memalign(std::size_t alignment, std::size_t n) {
  ++t_c_allocations;
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  ++t_c_allocations;
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  ++t_c_allocations;
  // POSIX: a power of two multiple of sizeof(void*); glibc's memalign would accept less.
  if (alignment % sizeof(void*) != 0 || (alignment & (alignment - 1)) != 0) return EINVAL;
  void* p = __libc_memalign(alignment, n);
  if (p == nullptr && n != 0) return ENOMEM;
  *out = p;
  return 0;
}
void* valloc(std::size_t n) {
  ++t_c_allocations;
  return __libc_valloc(n);
}
void* pvalloc(std::size_t n) {
  ++t_c_allocations;
  return __libc_pvalloc(n);
}
void free(void* p) { __libc_free(p); }
}  // extern "C"

namespace {
void* RawMalloc(std::size_t n) { return __libc_malloc(n); }
void* RawAligned(std::size_t alignment, std::size_t n) { return __libc_memalign(alignment, n); }
void RawFree(void* p) { __libc_free(p); }
}  // namespace
#else
namespace {
void* RawMalloc(std::size_t n) { return std::malloc(n); }
void* RawAligned(std::size_t alignment, std::size_t n) {
  return std::aligned_alloc(alignment, (n + alignment - 1) / alignment * alignment);
}
void RawFree(void* p) { std::free(p); }
}  // namespace
#endif

// operator new counts itself and takes its memory from glibc directly, so one `new` is one allocation.
void* operator new(std::size_t size) {
  ++t_cxx_allocations;
  if (void* p = RawMalloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  ++t_cxx_allocations;
  return RawMalloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept { return operator new(size, tag); }
void* operator new(std::size_t size, std::align_val_t align) {
  ++t_cxx_allocations;
  if (void* p = RawAligned(static_cast<std::size_t>(align), size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t align) { return operator new(size, align); }
void operator delete(void* p) noexcept { RawFree(p); }
void operator delete[](void* p) noexcept { RawFree(p); }
void operator delete(void* p, std::size_t) noexcept { RawFree(p); }
void operator delete[](void* p, std::size_t) noexcept { RawFree(p); }
void operator delete(void* p, std::align_val_t) noexcept { RawFree(p); }
void operator delete[](void* p, std::align_val_t) noexcept { RawFree(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { RawFree(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { RawFree(p); }

namespace locomanip::test {
AllocationGuard::AllocationGuard() : cxx_start_(t_cxx_allocations), c_start_(t_c_allocations) {}
AllocationGuard::~AllocationGuard() = default;
std::size_t AllocationGuard::cxx_allocations() const { return t_cxx_allocations - cxx_start_; }
std::size_t AllocationGuard::c_allocations() const { return t_c_allocations - c_start_; }
bool AllocationGuard::c_level_counting() { return LOCOMANIP_ALLOC_GUARD_C_LEVEL != 0; }
}  // namespace locomanip::test
