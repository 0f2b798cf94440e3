// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, initial value and final xor 0xFFFFFFFF): the checksum
// the MCAP format uses for chunks, the data section and the summary. Incremental: Crc32 c; c.Update(a);
// c.Update(b); c.value() equals Crc32Of(a + b).
#pragma once

#include <cstddef>
#include <cstdint>

namespace locomanip::record {

class Crc32 {
 public:
  void Update(const void* data, std::size_t size) noexcept;
  uint32_t value() const noexcept { return state_ ^ 0xFFFFFFFFu; }
  void Reset() noexcept { state_ = 0xFFFFFFFFu; }

 private:
  uint32_t state_ = 0xFFFFFFFFu;
};

uint32_t Crc32Of(const void* data, std::size_t size) noexcept;

}  // namespace locomanip::record
