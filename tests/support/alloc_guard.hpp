// AllocationGuard: counts every heap allocation made on this thread while it is alive — the global operator
// new family and the C allocator (malloc, calloc, realloc, posix_memalign, aligned_alloc, memalign, valloc,
// pvalloc), which Eigen's aligned allocation and C libraries call directly — after Drake's LimitMalloc.
// Real-time paths are tested with it: warm up once, then run the hot path inside a guard and assert
// allocations() == 0. Its self-test (tests/support/alloc_guard_test.cpp) shows it sees an Eigen dynamic
// temporary.
//
// Under AddressSanitizer or ThreadSanitizer the sanitizer owns malloc, so only operator new is counted there
// (c_level_counting() is false) and the self-test that needs the C level skips.
#pragma once
#include <cstddef>

namespace locomanip::test {

class AllocationGuard {
 public:
  AllocationGuard();
  ~AllocationGuard();
  AllocationGuard(const AllocationGuard&) = delete;
  AllocationGuard& operator=(const AllocationGuard&) = delete;
  // Allocations of either kind seen on this thread since construction.
  std::size_t allocations() const { return cxx_allocations() + c_allocations(); }
  // Through operator new / new[] (each counted once, not again as the malloc underneath).
  std::size_t cxx_allocations() const;
  // Through the C allocator, called directly (Eigen's aligned_malloc, C libraries such as libddsc).
  std::size_t c_allocations() const;
  // Whether the C allocator is interposed in this build (false under ASan/TSan).
  static bool c_level_counting();

 private:
  std::size_t cxx_start_, c_start_;
};

}  // namespace locomanip::test
