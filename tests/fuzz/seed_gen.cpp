// fuzz_seed_gen OUT_DIR: writes the binary seed inputs of the fuzz targets (tools/fuzz.sh seeds), built with
// the project's own writers so that the seeds are what the stack really produces:
//   OUT_DIR/fuzz_go2_frame/     LowCmd / LowState, sealed (StampHead + StampCrc), as raw struct bytes and as
//   CDR
//                               (dds_stream_write), with the mode byte of go2_frame_fuzz.cpp in front
//   OUT_DIR/fuzz_kinova_codec/  one valid frame of every protocol function (the codec's Encode*)
//   OUT_DIR/fuzz_mcap_reader/   small MCAP files from McapWriter (zstd / none, one and several chunks, with
//                               metadata; one cut short like a killed recorder)
//   OUT_DIR/fuzz_message_codec/    EncodeJson of every small message layout (zeroed and patterned messages)
#include <linux/can.h>
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "dds/dds.h"
#include "dds/ddsi/ddsi_cdrstream.h"
#include "drivers/go2/frame.hpp"
#include "drivers/go2/idl_convert.hpp"
#include "drivers/kinova/codec.hpp"
#include "record/mcap_writer.hpp"
#include "record/message_codec.hpp"
#include "record/message_layout.hpp"

namespace {

std::string out_dir;

void WriteFile(const std::string& target, const std::string& name, const void* data, size_t size) {
  const std::string dir = out_dir + "/" + target;
  ::mkdir(dir.c_str(), 0755);
  std::ofstream f(dir + "/" + name, std::ios::binary | std::ios::trunc);
  f.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!f) {
    std::fprintf(stderr, "cannot write %s/%s\n", dir.c_str(), name.c_str());
    std::exit(1);
  }
}

std::string ReadFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// ---- Go2 ----
template <class Image, class Idl>
void Go2Seeds(const char* name, uint8_t state_bit, const dds_topic_descriptor_t& desc, Image img) {
  using namespace locomanip::go2;
  StampHead(&img);
  StampCrc(&img);
  Idl idl;
  std::memset(&idl, 0, sizeof idl);
  ToIdl(img, &idl);
  std::vector<unsigned char> raw(1 + sizeof idl);
  raw[0] = state_bit;  // memory image path
  std::memcpy(raw.data() + 1, &idl, sizeof idl);
  WriteFile("fuzz_go2_frame", std::string(name) + "_raw.bin", raw.data(), raw.size());
  for (uint32_t xcdr : {1u, 2u}) {
    dds_ostream_t os;
    dds_ostream_init(&os, 0, xcdr);
    dds_stream_write(&os, reinterpret_cast<const char*>(&idl), desc.m_ops);
    std::vector<unsigned char> cdr(1 + os.m_index);
    cdr[0] = static_cast<unsigned char>(state_bit | 2u | (xcdr == 2 ? 8u : 0u));
    std::memcpy(cdr.data() + 1, os.m_buffer, os.m_index);
    dds_ostream_fini(&os);
    WriteFile("fuzz_go2_frame", std::string(name) + "_cdr_xcdr" + std::to_string(xcdr) + ".bin", cdr.data(),
              cdr.size());
  }
}

void Go2() {
  using namespace locomanip::go2;
  LowCmdImage cmd{};
  for (size_t i = 0; i < kMotorSlots; ++i) {
    cmd.motor_cmd[i].mode = i < kLegMotors ? kMotorModeServo : kMotorModeStop;
    cmd.motor_cmd[i].q = i < kLegMotors ? 0.1f * static_cast<float>(i) : kPosStopF;
    cmd.motor_cmd[i].dq = i < kLegMotors ? 0.0f : kVelStopF;
    cmd.motor_cmd[i].kp = i < kLegMotors ? 60.0f : 0.0f;
    cmd.motor_cmd[i].kd = i < kLegMotors ? 5.0f : 0.0f;
    cmd.motor_cmd[i].tau = 0.5f;
  }
  Go2Seeds<LowCmdImage, IdlLowCmd>("lowcmd", 0, unitree_go_msg_dds__LowCmd__desc, cmd);
  LowStateImage st{};
  st.imu_state.quaternion[0] = 1.0f;
  st.imu_state.accelerometer[2] = 9.81f;
  st.tick = 123456;
  for (size_t i = 0; i < kLegMotors; ++i) {
    st.motor_state[i].mode = kMotorModeServo;
    st.motor_state[i].q = -0.3f * static_cast<float>(i % 3);
    st.motor_state[i].tau_est = 1.25f;
    st.motor_state[i].temperature = 35;
  }
  st.foot_force[0] = 20;
  st.power_v = 28.5f;
  Go2Seeds<LowStateImage, IdlLowState>("lowstate", 1, unitree_go_msg_dds__LowState__desc, st);
}

// ---- Kinova ----
void Kinova() {
  using namespace locomanip::kinova;
  int n = 0;
  auto put = [&](const char* what, CodecStatus s, const can_frame& f) {
    if (s != CodecStatus::kOk) {
      std::fprintf(stderr, "kinova seed %s: %s\n", what, ToString(s));
      std::exit(1);
    }
    WriteFile("fuzz_kinova_codec", std::to_string(n++) + "_" + what + ".bin", &f, sizeof f);
  };
  can_frame f;
  put("torque_command", EncodeTorqueCommand(0x10, {0.5, -2.0, 7, CommandMode::kTorque}, &f), f);
  put("joint_feedback", EncodeJointFeedback(0x13, {1.0, -0.2, 3.5, 40.0, JointMode::kTorque, false, 3}, &f), f);
  put("error_report", EncodeErrorReport(0x11, {ErrorCode::kTorque, 1, 2, 31.5}, &f), f);
  put("finger_command", EncodeFingerCommand(0x16, {0.75, 0.5, 9}, &f), f);
  put("finger_feedback",
      EncodeFingerFeedback(0x18, {0.7, 0.1, 0.25, 30.0, JointMode::kPosition, false, 1}, &f), f);
  put("get_feedback", EncodeGetFeedback(0x12, &f), f);
  put("mode_switch_request", EncodeModeSwitchRequest(0x10, {RequestedMode::kTorque}, &f), f);
  put("mode_switch_reply", EncodeModeSwitchReply(0x10, {ModeSwitchResult::kNowTorque}, &f), f);
  put("clear_fault", EncodeClearFault(0x17, {ErrorCode::kNone}, &f), f);
  put("torque_safety_config", EncodeTorqueSafetyConfig(0x11, {25.0, 0.9}, &f), f);
  put("ack", EncodeAck(0x13, {Function::kTorqueSafetyConfig, AckResult::kAccepted}, &f), f);
}

// ---- MCAP and JSON ----
std::vector<const locomanip::record::MessageLayout*> SmallLayouts() {
  std::vector<const locomanip::record::MessageLayout*> out;
  for (const auto* l : locomanip::record::AllMessageLayouts())
    if (l->size <= 512) out.push_back(l);
  return out;
}

std::string PatternedMessage(const locomanip::record::MessageLayout& l, int k) {
  // Arbitrary bytes would give NaN floats and unterminated text; a message of small integers in every byte is
  // valid for every field kind.
  std::string bytes(l.size, '\0');
  for (uint32_t i = 0; i < l.size; ++i) bytes[i] = static_cast<char>((i * 7 + k) % 32 + 1);
  return bytes;
}

void Mcap(const std::string& tmp) {
  using namespace locomanip::record;
  const auto layouts = SmallLayouts();
  if (layouts.size() < 2) {
    std::fprintf(stderr, "need two small layouts\n");
    std::exit(1);
  }
  struct Variant {
    const char* name;
    Compression compression;
    size_t chunk_size;
    int truncate_percent;  // 0: keep whole
  };
  for (const Variant& v : {Variant{"zstd_one_chunk", Compression::kZstd, 1u << 20, 0},
                           Variant{"none_three_chunks", Compression::kNone, 600, 0},
                           Variant{"zstd_chunks_metadata", Compression::kZstd, 700, 0},
                           Variant{"none_killed_recorder", Compression::kNone, 500, 70}}) {
    const std::string path = tmp + "/" + v.name + ".mcap";
    {
      WriterOptions o;
      o.compression = v.compression;
      o.chunk_size = v.chunk_size;
      o.library = "locomanip fuzz_seed_gen";
      McapWriter w(path, o);
      if (std::string(v.name).find("metadata") != std::string::npos)
        w.AddMetadata("locomanip.recording", {{"stack", "fuzz"}, {"clock", "lockstep"}});
      uint16_t channels[2];
      for (int c = 0; c < 2; ++c) {
        const MessageLayout& l = *layouts[static_cast<size_t>(c)];
        const uint16_t schema = w.AddSchema(l.type_name, "jsonschema", "{\"type\":\"object\"}");
        channels[c] = w.AddChannel(schema, c == 0 ? "go2.state" : "arm.state", "json",
                                   {{"layout_hash", LayoutHashText(l.layout_hash)}});
      }
      for (int k = 0; k < 6; ++k) {
        const int c = k % 2;
        const MessageLayout& l = *layouts[static_cast<size_t>(c)];
        const std::string bytes = PatternedMessage(l, k);
        w.WriteMessage(channels[c], static_cast<uint32_t>(k), 1000000u * static_cast<uint64_t>(k),
                       1000000u * static_cast<uint64_t>(k), EncodeJson(l, bytes.data()));
      }
      w.Close();
    }
    std::string file = ReadFile(path);
    if (v.truncate_percent > 0) file.resize(file.size() * static_cast<size_t>(v.truncate_percent) / 100);
    WriteFile("fuzz_mcap_reader", std::string(v.name) + ".mcap", file.data(), file.size());
    std::remove(path.c_str());
  }
}

void MessageJson() {
  using namespace locomanip::record;
  for (const auto* l : SmallLayouts()) {
    const std::string zero(l->size, '\0');
    const std::string a = EncodeJson(*l, zero.data());
    const std::string b = EncodeJson(*l, PatternedMessage(*l, 3).data());
    std::string name = l->type_name;
    for (char& c : name)
      if (c == '.') c = '_';
    WriteFile("fuzz_message_codec", name + "_zero.json", a.data(), a.size());
    WriteFile("fuzz_message_codec", name + "_pattern.json", b.data(), b.size());
  }
  const std::string misc[] = {
      R"({"a":[1,2.5,-3e-2,true,false,null],"s":"\u00e9\ud83d\ude00\n\t\"x\"","o":{"k":{}}})",
      R"([[], {}, "", 0, -0, 1E+2])", R"("\u0000\u00ff")", R"(18446744073709551615)"};
  int i = 0;
  for (const std::string& m : misc)
    WriteFile("fuzz_message_codec", "misc_" + std::to_string(i++) + ".json", m.data(), m.size());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seed_gen OUT_DIR\n");
    return 2;
  }
  out_dir = argv[1];
  ::mkdir(out_dir.c_str(), 0755);
  Go2();
  Kinova();
  Mcap(out_dir);
  MessageJson();
  std::printf("seeds written under %s\n", out_dir.c_str());
  return 0;
}
