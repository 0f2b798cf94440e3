// Self-test of the allocation guard (alloc_guard.hpp): it must see what the real-time tests rely on it to see,
// above all an Eigen dynamic temporary, whose memory comes from std::malloc through Eigen's aligned allocator
// and which a guard of operator new alone (the guard before issue #20) missed.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdlib>
#include <malloc.h>
#include <memory>
#include <vector>

#include "alloc_guard.hpp"

namespace locomanip::test {
namespace {

// Keeps the compiler from eliding a malloc/free pair or a dead temporary.
template <class T>
void Escape(T* p) {
  asm volatile("" : : "g"(p) : "memory");
}

TEST(AllocationGuard, SeesAnEigenDynamicTemporary) {
  if (!AllocationGuard::c_level_counting()) GTEST_SKIP() << "the sanitizer owns malloc: operator new only";
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(6, 6), b = Eigen::MatrixXd::Random(6, 6);
  Eigen::MatrixXd c(6, 6);
  AllocationGuard guard;
  c.noalias() = a * b;  // into preallocated storage: no allocation
  Escape(c.data());
  EXPECT_EQ(guard.allocations(), 0u);
  const Eigen::MatrixXd temporary = a * b + c;  // a dynamic temporary, as a slip in a control loop would make
  Escape(temporary.data());
  EXPECT_GE(guard.c_allocations(), 1u);
  EXPECT_EQ(guard.cxx_allocations(), 0u);  // Eigen does not use operator new for it
}

TEST(AllocationGuard, FixedSizeEigenDoesNotAllocate) {
  Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Random(), b = a.transpose();
  AllocationGuard guard;
  Eigen::Matrix<double, 6, 6> c = a * b + a;
  Escape(c.data());
  EXPECT_EQ(guard.allocations(), 0u);
}

TEST(AllocationGuard, CountsEveryFunctionOfTheCAllocatorOnce) {
  if (!AllocationGuard::c_level_counting()) GTEST_SKIP() << "the sanitizer owns malloc: operator new only";
  AllocationGuard guard;
  void* p = std::malloc(24);
  Escape(p);
  p = std::realloc(p, 4096);
  Escape(p);
  std::free(p);
  void* q = std::calloc(4, 8);
  Escape(q);
  std::free(q);
  void* r = nullptr;
  ASSERT_EQ(posix_memalign(&r, 64, 128), 0);
  Escape(r);
  std::free(r);
  void* s = std::aligned_alloc(64, 128);
  Escape(s);
  std::free(s);
  void* t = memalign(32, 100);
  Escape(t);
  std::free(t);
  EXPECT_EQ(guard.c_allocations(), 6u);
  EXPECT_EQ(guard.cxx_allocations(), 0u);
}

TEST(AllocationGuard, CountsOperatorNewOnceAndOnlyOnThisThread) {
  AllocationGuard guard;
  auto v = std::make_unique<std::vector<int>>(100);
  Escape(v.get());
  EXPECT_EQ(guard.cxx_allocations(), 2u);  // the vector object and its buffer
  EXPECT_EQ(guard.c_allocations(), 0u);    // not counted again as the malloc underneath
}

}  // namespace
}  // namespace locomanip::test
