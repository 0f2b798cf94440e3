// Claims about allocation on the hot paths, after warm-up: our code (CRC, checks, conversions, Write, Take*,
// WaitForData) performs no operator-new allocation; measured at the C level by interposing malloc for this
// binary (tests/support/alloc_guard.hpp), Cyclone DDS 0.10.2 does not allocate on the calling thread in dds_take or dds_waitset_wait, but
// dds_write allocates 2 blocks per sample (a 256-byte serdata and a 4 KiB serialisation buffer grown by
// realloc in dds_stream_write_sampleLE), freed when the sample leaves the writer history. That figure is
// pinned here so that a change in either direction is noticed (README.md "Allocation"). Cyclone's own threads
// (receive, delivery, lease/GC) are not measured: they are not the RT thread.
#include <gtest/gtest.h>

#include <chrono>
#include <cstddef>
#include <cstdio>

#include "alloc_guard.hpp"
#include "drivers/go2/crc.hpp"
#include "drivers/go2/dds_link.hpp"
#include "drivers/go2/idl_convert.hpp"

namespace locomanip::go2 {
namespace {

using namespace std::chrono_literals;

// Counts both kinds of allocation on this thread inside a scope (the shared guard interposes malloc for every
// test binary, libddsc's calls included: tests/support/alloc_guard.hpp).
class Counted {
 public:
  std::size_t cxx() const { return guard_.cxx_allocations(); }
  std::size_t c() const { return guard_.c_allocations(); }

 private:
  locomanip::test::AllocationGuard guard_;
};

Go2DdsConfig Loopback(uint32_t domain) {
  Go2DdsConfig c = Go2DdsConfig::Simulator();
  c.domain_id = domain;
  return c;
}

TEST(Go2NoAlloc, InterposedMallocIsSeen) {
  if (!locomanip::test::AllocationGuard::c_level_counting()) GTEST_SKIP() << "the sanitizer owns malloc";
  Counted n;
  void* p = std::malloc(16);
  asm volatile("" : : "g"(p) : "memory");  // or the compiler may elide the malloc/free pair
  std::free(p);
  EXPECT_EQ(n.c(), 1u);
}

TEST(Go2NoAlloc, CrcChecksAndConversionsDoNotAllocate) {
  LowStateImage s{};
  IdlLowState idl{};
  LowCmdImage c = CanonicalLowCmd();
  IdlLowCmd idl_cmd{};
  Counted n;
  for (int i = 0; i < 100; ++i) {
    s.tick = static_cast<uint32_t>(i);
    StampCrc(&s);
    (void)CheckFrame(s);
    ToIdl(s, &idl);
    FromIdl(idl, &s);
    StampCrc(&c);
    (void)CheckFrame(c);
    ToIdl(c, &idl_cmd);
    FromIdl(idl_cmd, &c);
  }
  EXPECT_EQ(n.cxx(), 0u);
  EXPECT_EQ(n.c(), 0u);
}

TEST(Go2NoAlloc, WriteTakeAndWaitDoNotAllocateAfterWarmUp) {
  Go2DdsParticipant sim(Loopback(70));
  Go2DdsParticipant driver(Loopback(70));
  LowStateWriter writer(sim);
  LowStateReader reader(driver);
  ASSERT_TRUE(writer.WaitForReaders(1, 5s));
  LowStateImage s{};
  LowStateImage out{};
  auto cycle = [&](uint32_t t) {
    s.tick = t;
    writer.Write(s);
    reader.WaitForData(10ms);
    reader.TakeLatest(&out);
  };
  for (uint32_t t = 1; t <= 200; ++t) cycle(t);  // warm-up: pools, caches, first-use allocations

  std::size_t write_c = 0, write_cxx = 0, take_c = 0, take_cxx = 0, wait_c = 0;
  for (uint32_t t = 201; t <= 1200; ++t) {
    s.tick = t;
    {
      Counted n;
      writer.Write(s);
      write_c += n.c();
      write_cxx += n.cxx();
    }
    {
      Counted n;
      reader.WaitForData(10ms);
      wait_c += n.c();
    }
    {
      Counted n;
      reader.TakeLatest(&out);
      reader.TakeEach([](const LowStateImage&) {});
      take_c += n.c();
      take_cxx += n.cxx();
    }
  }
  std::printf(
      "1000 cycles after warm-up: Write %zu C allocations (%zu new), WaitForData %zu, Take %zu (%zu new)\n",
      write_c, write_cxx, wait_c, take_c, take_cxx);
  RecordProperty("write_c_allocs", std::to_string(write_c));
  RecordProperty("take_c_allocs", std::to_string(take_c));
  EXPECT_EQ(reader.counters().accepted, 1200u);
  EXPECT_EQ(write_cxx, 0u);
  EXPECT_EQ(take_cxx, 0u);
  EXPECT_EQ(take_c, 0u);
  EXPECT_EQ(wait_c, 0u);
  // Cyclone's per-sample serdata + buffer, with a matched reader (README.md "Allocation").
  EXPECT_LE(write_c, 2u * 1000u);
}

}  // namespace
}  // namespace locomanip::go2
