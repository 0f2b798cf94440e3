#include "drivers/teleop/go2_remote.hpp"

#include <bit>
#include <cmath>
#include <initializer_list>

namespace locomanip::teleop {

namespace {

float FloatLE(const uint8_t* p) noexcept {
  const uint32_t w = static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8 |
                     static_cast<uint32_t>(p[2]) << 16 | static_cast<uint32_t>(p[3]) << 24;
  return std::bit_cast<float>(w);
}

}  // namespace

Go2RemoteStatus DecodeGo2Remote(const uint8_t* bytes, Go2RemoteSample* out) noexcept {
  Go2RemoteSample s;
  s.buttons = static_cast<uint16_t>(bytes[2] | bytes[3] << 8);
  s.lx = FloatLE(bytes + 4);
  s.rx = FloatLE(bytes + 8);
  s.ry = FloatLE(bytes + 12);
  s.l2 = FloatLE(bytes + 16);
  s.ly = FloatLE(bytes + 20);
  for (float v : {s.lx, s.rx, s.ry, s.l2, s.ly}) {
    if (!std::isfinite(v)) return Go2RemoteStatus::kNonFinite;
    if (std::fabs(v) > 1.0f + kRangeTolerance) return Go2RemoteStatus::kOutOfRange;
  }
  *out = s;
  return Go2RemoteStatus::kOk;
}

}  // namespace locomanip::teleop
