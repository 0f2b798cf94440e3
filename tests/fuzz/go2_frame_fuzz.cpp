// fuzz_go2_frame: Go2 LowState / LowCmd receive path (drivers/go2): bytes -> the idlc C struct -> FromIdl ->
// CheckFrame (-> ToGo2State for an accepted LowState), as dds_link.cpp does for every sample.
//
// Input: byte 0 selects the path, the rest is the payload.
//   bit 0: 0 = LowCmd_, 1 = LowState_
//   bit 1: 0 = the payload is the C struct's memory, copied field by field over a zeroed struct (short input
//              = zero tail), as a transport handing us any bit pattern would;
//          1 = the payload is CDR (no encapsulation header), validated and byte-swapped by Cyclone DDS's
//              dds_stream_normalize_data and read by dds_stream_read, the path a received sample takes
//              (bit 2: byte-swap, i.e. the sender had the other endianness; bit 3: XCDR2 instead of XCDR1).
//   the last payload byte (when present) picks which bit the single-bit-flip property flips.
// Properties (beyond no crash / no sanitizer report):
//   1. CheckFrame's status is the documented first failing check (CRC, head, level_flag, finite), recomputed
//      here from the image.
//   2. StampCrc(image) passes the CRC check; StampHead + StampCrc passes everything but the finite check.
//   3. After StampCrc, flipping any one bit of a byte the CRC covers (not padding, not the crc field) makes
//      CheckFrame report kBadCrc (CRC-32 detects every single-bit error).
//   4. ToIdl(FromIdl(x)) converts back to the same image (the two directions agree).
//   5. CDR path: what dds_stream_write serialises from the read sample normalises and reads back to the same
//      image.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <vector>

#include "dds/dds.h"
#include "dds/ddsi/ddsi_cdrstream.h"
#include "drivers/go2/crc.hpp"
#include "drivers/go2/frame.hpp"
#include "drivers/go2/go2_state_convert.hpp"
#include "drivers/go2/idl_convert.hpp"
#include "tests/fuzz/fuzz_common.hpp"

namespace {

using namespace locomanip::go2;

template <class Image>
struct Traits;
template <>
struct Traits<LowCmdImage> {
  using Idl = IdlLowCmd;
  static const dds_topic_descriptor_t& desc() { return unitree_go_msg_dds__LowCmd__desc; }
};
template <>
struct Traits<LowStateImage> {
  using Idl = IdlLowState;
  static const dds_topic_descriptor_t& desc() { return unitree_go_msg_dds__LowState__desc; }
};

bool AllFinite(const LowCmdImage& c) {
  for (const MotorCmdImage& m : c.motor_cmd)
    for (float x : {m.q, m.dq, m.tau, m.kp, m.kd})
      if (!std::isfinite(x)) return false;
  return true;
}
bool AllFinite(const LowStateImage& s) {
  const IMUStateImage& imu = s.imu_state;
  for (float x : imu.quaternion)
    if (!std::isfinite(x)) return false;
  for (const float* v : {imu.gyroscope, imu.accelerometer, imu.rpy})
    for (int i = 0; i < 3; ++i)
      if (!std::isfinite(v[i])) return false;
  for (const MotorStateImage& m : s.motor_state)
    for (float x : {m.q, m.dq, m.ddq, m.tau_est, m.q_raw, m.dq_raw, m.ddq_raw})
      if (!std::isfinite(x)) return false;
  for (float x : {s.adc_reel, s.power_v, s.power_a})
    if (!std::isfinite(x)) return false;
  return true;
}

// Byte offsets of an image the CRC covers: not padding (WithZeroPadding clears them), not the crc field.
template <class Image>
const std::vector<size_t>& CoveredBytes() {
  static const std::vector<size_t> covered = [] {
    Image ones;
    std::memset(&ones, 0xFF, sizeof ones);
    const Image cleared = WithZeroPadding(ones);
    unsigned char bytes[sizeof(Image)];
    std::memcpy(bytes, &cleared, sizeof bytes);
    std::vector<size_t> out;
    for (size_t i = 0; i + 4 < sizeof(Image); ++i)  // the last word is the crc
      if (bytes[i] == 0xFF) out.push_back(i);
    return out;
  }();
  return covered;
}

template <class Image>
FrameStatus Expected(const Image& img, const FrameChecks& checks) {
  if (checks.crc && ComputeCrc(img) != img.crc) return FrameStatus::kBadCrc;
  if (checks.head_and_level) {
    if (img.head[0] != kHead0 || img.head[1] != kHead1) return FrameStatus::kBadHead;
    if (img.level_flag != checks.level_flag) return FrameStatus::kBadLevelFlag;
  }
  if (checks.finite && !AllFinite(img)) return FrameStatus::kNonFinite;
  return FrameStatus::kOk;
}

// Reads CDR `bytes` into *sample; false if Cyclone's normalisation rejects them. *consumed = CDR size used.
template <class Idl>
bool ReadCdr(const dds_topic_descriptor_t& desc, std::vector<unsigned char>* bytes, bool bswap, uint32_t xcdr,
             Idl* sample, uint32_t* consumed) {
  if (bytes->empty()) return false;  // (and data() may be null, which the nonnull API must not get)
  uint32_t off = 0;
  if (dds_stream_normalize_data(reinterpret_cast<char*>(bytes->data()), &off,
                                static_cast<uint32_t>(bytes->size()), bswap, xcdr, desc.m_ops) == nullptr)
    return false;
  FUZZ_CHECK(off <= bytes->size(), "normalize consumed %u of %zu bytes", off, bytes->size());
  dds_istream_t is;
  dds_istream_init(&is, off, bytes->data(), xcdr);
  std::memset(sample, 0, sizeof *sample);
  dds_stream_read(&is, reinterpret_cast<char*>(sample), desc.m_ops);
  FUZZ_CHECK(is.m_index <= off, "dds_stream_read read %u bytes of %u", is.m_index, off);
  *consumed = off;
  return true;
}

template <class Image>
void Run(const uint8_t* data, size_t size, bool cdr, bool bswap, uint32_t xcdr) {
  using Idl = typename Traits<Image>::Idl;
  const dds_topic_descriptor_t& desc = Traits<Image>::desc();
  Idl idl;
  std::memset(&idl, 0, sizeof idl);
  if (cdr) {
    std::vector<unsigned char> bytes(data, data + size);
    uint32_t consumed = 0;
    if (!ReadCdr(desc, &bytes, bswap, xcdr, &idl, &consumed)) return;
    // Property 5: serialise the sample again; it must read back to the same image.
    dds_ostream_t os;
    dds_ostream_init(&os, 0, xcdr);
    dds_stream_write(&os, reinterpret_cast<const char*>(&idl), desc.m_ops);
    std::vector<unsigned char> again(os.m_buffer, os.m_buffer + os.m_index);
    dds_ostream_fini(&os);
    FUZZ_CHECK(again.size() == consumed, "re-serialised %zu bytes, the input's sample had %u", again.size(),
               consumed);
    Idl idl2;
    uint32_t consumed2 = 0;
    FUZZ_CHECK(ReadCdr(desc, &again, false, xcdr, &idl2, &consumed2), "re-serialised sample rejected");
    Image a{}, b{};
    FromIdl(idl, &a);
    FromIdl(idl2, &b);
    FUZZ_CHECK(std::memcmp(&a, &b, sizeof a) == 0, "CDR round trip changed the image");
  } else {
    std::memcpy(&idl, data, std::min(size, sizeof idl));
  }

  Image img;
  std::memset(&img, 0xA5, sizeof img);  // FromIdl must overwrite every byte, padding included
  FromIdl(idl, &img);
  const Image zero_padded = WithZeroPadding(img);
  FUZZ_CHECK(std::memcmp(&img, &zero_padded, sizeof img) == 0, "FromIdl left non-zero padding");

  // Property 1: the status is the first failing check, for the default and a few other check sets.
  const FrameChecks sets[] = {FrameChecks{}, FrameChecks{false, true, kLevelLow, true},
                              FrameChecks{true, false, kLevelLow, false},
                              FrameChecks{true, true, kLevelHigh, true}};
  for (const FrameChecks& c : sets) {
    const FrameStatus got = CheckFrame(img, c);
    const FrameStatus want = Expected(img, c);
    FUZZ_CHECK(got == want, "CheckFrame says %s, expected %s", ToString(got), ToString(want));
  }
  if (CheckFrame(img) == FrameStatus::kOk) {
    if constexpr (std::is_same_v<Image, LowStateImage>) {
      locomanip::ipc::Go2State state{};
      ToGo2State(img, &state);
    }
  }

  // Property 4: back to the IDL struct and again.
  Idl back;
  std::memset(&back, 0, sizeof back);
  ToIdl(img, &back);
  Image img2;
  FromIdl(back, &img2);
  FUZZ_CHECK(std::memcmp(&img, &img2, sizeof img) == 0, "FromIdl(ToIdl(image)) != image");

  // Property 2: sealing makes the frame pass.
  Image sealed = img;
  StampCrc(&sealed);
  FUZZ_CHECK(CheckFrame(sealed, FrameChecks{true, false, kLevelLow, false}) == FrameStatus::kOk,
             "a frame whose CRC was stamped fails the CRC check");
  StampHead(&sealed);
  StampCrc(&sealed);
  const FrameStatus s = CheckFrame(sealed);
  FUZZ_CHECK(s == (AllFinite(sealed) ? FrameStatus::kOk : FrameStatus::kNonFinite),
             "a stamped frame gives %s", ToString(s));

  // Property 3: one flipped covered bit is always a CRC failure.
  const std::vector<size_t>& covered = CoveredBytes<Image>();
  const uint8_t pick = size > 0 ? data[size - 1] : 0;
  const size_t byte = covered[(static_cast<size_t>(pick) * 2654435761u) % covered.size()];
  unsigned char raw[sizeof(Image)];
  std::memcpy(raw, &sealed, sizeof raw);
  raw[byte] ^= static_cast<unsigned char>(1u << (pick & 7));
  Image flipped;
  std::memcpy(&flipped, raw, sizeof flipped);
  const FrameStatus f = CheckFrame(flipped, FrameChecks{true, false, kLevelLow, false});
  FUZZ_CHECK(f == FrameStatus::kBadCrc, "bit %u of byte %zu flipped after StampCrc: %s", pick & 7u, byte,
             ToString(f));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const uint8_t mode = data[0];
  const bool state = mode & 1, cdr = mode & 2, bswap = mode & 4;
  const uint32_t xcdr = (mode & 8) ? 2 : 1;  // CDR_ENC_VERSION_2 / _1 (dds/ddsi/q_protocol.h)
  if (state)
    Run<LowStateImage>(data + 1, size - 1, cdr, bswap, xcdr);
  else
    Run<LowCmdImage>(data + 1, size - 1, cdr, bswap, xcdr);
  return 0;
}
