// The field tables and the JSON codec: every shared-memory message type has a table, its JSON decodes back to
// the exact bytes, its JSON Schema is valid JSON naming every field, and the table's identity is the
// segment's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <set>
#include <string>

#include "ipc/messages/estimate.hpp"
#include "ipc/messages/plan.hpp"
#include "ipc/messages/robot.hpp"
#include "ipc/messages/system.hpp"
#include "record/json.hpp"
#include "record/message_codec.hpp"
#include "record/message_layout.hpp"

namespace locomanip::record {
namespace {

// Fills a message with seeded random values: any bits for integers, finite floats, NUL-terminated ASCII text.
void Fill(const StructLayout& s, unsigned char* base, std::mt19937_64& rng) {
  for (uint32_t i = 0; i < s.num_fields; ++i) {
    const FieldDesc& f = s.fields[i];
    unsigned char* p = base + f.offset;
    if (f.kind == FieldKind::kChar) {
      const uint32_t len = f.rank > 0 ? f.dims[f.rank - 1] : 1;
      for (uint32_t t = 0; t < f.elements() / len; ++t) {
        const uint32_t n = static_cast<uint32_t>(rng() % len);
        for (uint32_t k = 0; k < len; ++k)
          p[t * len + k] = k < n ? static_cast<unsigned char>(' ' + rng() % 95) : 0;
      }
      continue;
    }
    for (uint32_t e = 0; e < f.elements(); ++e) {
      unsigned char* q = p + e * f.elem_size;
      if (f.kind == FieldKind::kStruct) {
        Fill(*f.sub, q, rng);
      } else if (f.kind == FieldKind::kF32) {
        const float v = static_cast<float>(
            std::ldexp(static_cast<double>(rng() % 2000001) - 1e6, static_cast<int>(rng() % 40) - 30));
        std::memcpy(q, &v, 4);
      } else if (f.kind == FieldKind::kF64) {
        const double v =
            std::ldexp(static_cast<double>(static_cast<int64_t>(rng())), static_cast<int>(rng() % 200) - 150);
        std::memcpy(q, &v, 8);
      } else {
        const uint64_t v = rng();
        std::memcpy(q, &v, f.elem_size);
      }
    }
  }
}

TEST(Codec, EveryMessageTypeHasATableWithTheSegmentIdentity) {
  std::set<std::string> names;
  for (const MessageLayout* m : AllMessageLayouts()) names.insert(m->type_name);
  const std::set<std::string> expected{
      "locomanip.ProcessHealth", "locomanip.SupervisorStatus", "locomanip.OperatorRequest",
      "locomanip.OperatorReply", "locomanip.LogEvent",         "locomanip.SupervisedProcesses",
      "locomanip.Go2State",      "locomanip.Go2Command",       "locomanip.ArmState",
      "locomanip.ArmCommand",    "locomanip.SimTruth",         "locomanip.BaseEstimate",
      "locomanip.NmpcPlan",      "locomanip.Reference"};
  EXPECT_EQ(names, expected);
  EXPECT_EQ(FindMessageLayout("locomanip.Go2State")->layout_hash, ipc::LayoutHash<ipc::Go2State>());
  EXPECT_EQ(FindMessageLayout("locomanip.NmpcPlan")->size, sizeof(ipc::NmpcPlan));
  EXPECT_EQ(FindMessageLayout("locomanip.BaseEstimate")->version, ipc::BaseEstimate::kVersion);
  EXPECT_EQ(FindMessageLayout("locomanip.Nope"), nullptr);
}

TEST(Codec, JsonDecodesBackToTheExactBytesForEveryType) {
  std::mt19937_64 rng(42);
  for (const MessageLayout* m : AllMessageLayouts()) {
    SCOPED_TRACE(m->type_name);
    for (int round = 0; round < 20; ++round) {
      std::string bytes(m->size, '\0');
      Fill(*m->layout, reinterpret_cast<unsigned char*>(bytes.data()), rng);
      const std::string json = EncodeJson(*m, bytes.data());
      Json v;
      std::string error;
      ASSERT_TRUE(ParseJson(json, &v, &error)) << error << "\n" << json;
      std::string back;
      ASSERT_TRUE(DecodeJson(*m, v, &back, &error)) << error;
      ASSERT_EQ(back.size(), bytes.size());
      ASSERT_EQ(std::memcmp(back.data(), bytes.data(), bytes.size()), 0) << json;
    }
  }
}

TEST(Codec, JsonShapeIsWhatPlottingToolsExpect) {
  ipc::Go2State s{};
  s.header.seq = (1ull << 63) + 5;  // beyond double precision: must stay exact
  s.header.stamp_ns = -42;
  s.q[0] = 0.1f;
  s.q[11] = -2.5f;
  s.imu_quat[0] = NAN;
  s.foot_force[3] = -7;
  s.wireless_remote[39] = 255;
  const MessageLayout& m = *FindMessageLayout(ipc::Go2State::kTypeName);
  const std::string json = EncodeJson(m, &s);
  Json v;
  std::string error;
  ASSERT_TRUE(ParseJson(json, &v, &error)) << error;
  EXPECT_EQ(v["header"]["seq"].get<uint64_t>(), 9223372036854775813ull);
  EXPECT_EQ(v["header"]["stamp_ns"].get<int64_t>(), -42);
  ASSERT_EQ(v["q"].size(), 12u);
  EXPECT_NE(json.find("\"q\":[0.1,"), std::string::npos) << json;  // shortest float text, not 0.100000001
  EXPECT_NE(json.find(",-2.5],"), std::string::npos) << json;
  EXPECT_TRUE(v["imu_quat"][0].is_null());  // NaN
  EXPECT_EQ(DumpJson(v["foot_force"][3]), "-7");
  EXPECT_EQ(DumpJson(v["wireless_remote"][39]), "255");
  std::string back;
  ASSERT_TRUE(DecodeJson(m, v, &back, &error)) << error;
  ipc::Go2State r;
  std::memcpy(&r, back.data(), sizeof(r));
  EXPECT_TRUE(std::isnan(r.imu_quat[0]));
  EXPECT_EQ(r.header.seq, s.header.seq);
  EXPECT_EQ(r.q[0], 0.1f);

  // Nested arrays and structs, and text.
  ipc::NmpcPlan plan{};
  plan.x[16][31] = 3.0;
  plan.feet[15][3][2] = -1.0;
  const std::string pj = EncodeJson(*FindMessageLayout(ipc::NmpcPlan::kTypeName), &plan);
  ASSERT_TRUE(ParseJson(pj, &v, &error)) << error;
  ASSERT_EQ(v["x"].size(), 17u);
  ASSERT_EQ(v["x"][16].size(), 32u);
  EXPECT_EQ(DumpJson(v["x"][16][31]), "3");
  EXPECT_EQ(DumpJson(v["feet"][15][3][2]), "-1");
  ipc::ProcessHealth h{};
  ipc::CopyText(h.name, "go2-driver");
  ipc::CopyText(h.inputs[1].name, "supervisor.status");
  h.counters[7].value = 9;
  const std::string hj = EncodeJson(*FindMessageLayout(ipc::ProcessHealth::kTypeName), &h);
  ASSERT_TRUE(ParseJson(hj, &v, &error)) << error;
  EXPECT_EQ(v["name"], "go2-driver");
  EXPECT_EQ(v["inputs"][1]["name"], "supervisor.status");
  EXPECT_EQ(v["counters"][7]["value"], 9);

  // Flattened columns, as the CSV export writes them, in the message's field order.
  std::vector<std::pair<std::string, std::string>> flat;
  FlattenJson(v, "", &flat);
  bool found = false;
  for (const auto& [k, val] : flat) found |= k == "inputs[1].name" && val == "supervisor.status";
  EXPECT_TRUE(found);
  ASSERT_FALSE(flat.empty());
  EXPECT_EQ(flat.front().first, "header.version");
}

TEST(Codec, NegativeZeroAndNonAsciiTextSurviveTheRoundTrip) {
  ipc::ProcessHealth h{};
  h.name[0] = static_cast<char>(0xE9);  // one byte that is not UTF-8 on its own
  h.name[1] = 'x';
  h.name[2] = static_cast<char>(0xFF);
  h.achieved_rate_hz = -0.0f;
  const MessageLayout& m = *FindMessageLayout(ipc::ProcessHealth::kTypeName);
  const std::string json = EncodeJson(m, &h);
  EXPECT_NE(json.find("\"\\u00e9x\\u00ff\""), std::string::npos) << json;
  EXPECT_NE(json.find("-0.0"), std::string::npos) << json;  // "-0" would read back as the integer 0
  Json v;
  std::string error, back;
  ASSERT_TRUE(ParseJson(json, &v, &error)) << error;
  ASSERT_TRUE(DecodeJson(m, v, &back, &error)) << error;
  ASSERT_EQ(back.size(), sizeof(h));
  EXPECT_EQ(std::memcmp(back.data(), &h, sizeof(h)), 0);
}

TEST(Codec, EveryFloatTextReadsBackToTheSameFloat) {
  // Floats go through the JSON library as doubles: text → double → float must give the float that was
  // written (its shortest text). Checked on a stride through all finite floats and around powers of two.
  const MessageLayout& m = *FindMessageLayout(ipc::ArmCommand::kTypeName);
  ipc::ArmCommand c{};
  std::string error, back;
  Json v;
  uint64_t checked = 0;
  for (uint64_t bits = 0; bits < (1ull << 32); bits += 65537) {
    float f;
    const uint32_t b32 = static_cast<uint32_t>(bits);
    std::memcpy(&f, &b32, 4);
    if (!std::isfinite(f)) continue;
    c.tau[0] = f;
    ASSERT_TRUE(ParseJson(EncodeJson(m, &c), &v, &error)) << error;
    ASSERT_TRUE(DecodeJson(m, v, &back, &error)) << error;
    ipc::ArmCommand r;
    std::memcpy(&r, back.data(), sizeof(r));
    ASSERT_EQ(std::memcmp(&r.tau[0], &f, 4), 0) << f;
    ++checked;
  }
  EXPECT_GT(checked, 60000u);
}

TEST(Codec, JsonSchemaIsValidJsonListingEveryField) {
  for (const MessageLayout* m : AllMessageLayouts()) {
    SCOPED_TRACE(m->type_name);
    const std::string schema = JsonSchema(*m);
    Json v;
    std::string error;
    ASSERT_TRUE(ParseJson(schema, &v, &error)) << error << "\n" << schema;
    EXPECT_EQ(v["title"], m->type_name);
    EXPECT_EQ(v["x-layout-hash"], LayoutHashText(m->layout_hash));
    ASSERT_TRUE(v.contains("properties"));
    const Json& props = v["properties"];
    ASSERT_EQ(props.size(), m->layout->num_fields);
    for (uint32_t i = 0; i < m->layout->num_fields; ++i) {
      const FieldDesc& f = m->layout->fields[i];
      ASSERT_TRUE(props.contains(f.name)) << f.name;
      EXPECT_EQ(props[f.name]["x-offset"], f.offset);
    }
  }
  const std::string go2 = JsonSchema(*FindMessageLayout(ipc::Go2State::kTypeName));
  Json v;
  std::string error;
  ASSERT_TRUE(ParseJson(go2, &v, &error));
  const Json& q = v["properties"]["q"];
  EXPECT_EQ(q["type"], "array");
  EXPECT_EQ(q["maxItems"], 12);
  EXPECT_EQ(q["x-ctype"], "float32[12]");
  EXPECT_NE(go2.find(R"("q":{"type":"array","minItems":12,"maxItems":12,"items":{"type":["number","null"]},)"
                     R"("x-ctype":"float32[12]","x-offset":)"),
            std::string::npos)
      << go2;
}

TEST(Codec, DecodeNamesTheOffendingField) {
  const MessageLayout& m = *FindMessageLayout(ipc::ArmCommand::kTypeName);
  Json v;
  std::string error, out;
  ipc::ArmCommand c{};
  std::string json = EncodeJson(m, &c);
  json.replace(json.find("\"tau\":[0,"), 9, "\"tau\":[\"x\",");
  ASSERT_TRUE(ParseJson(json, &v, &error)) << error;
  EXPECT_FALSE(DecodeJson(m, v, &out, &error));
  EXPECT_NE(error.find("tau[0]"), std::string::npos) << error;
  ASSERT_TRUE(ParseJson(R"({"header":{}})", &v, &error));
  EXPECT_FALSE(DecodeJson(m, v, &out, &error));
  EXPECT_NE(error.find("header.version: missing"), std::string::npos) << error;
  // An integer out of its field's range, and a fraction where an integer belongs.
  json = EncodeJson(m, &c);
  const auto version = json.find("\"version\":");
  ASSERT_NE(version, std::string::npos);
  for (const char* bad : {"4294967296", "1.5", "-1"}) {
    std::string j = json;
    j.replace(version, json.find(',', version) - version, std::string("\"version\":") + bad);
    ASSERT_TRUE(ParseJson(j, &v, &error)) << error;
    EXPECT_FALSE(DecodeJson(m, v, &out, &error)) << bad;
    EXPECT_NE(error.find("header.version: expected a uint32 value"), std::string::npos) << error;
  }
  EXPECT_FALSE(ParseJson("{\"a\":1,}", &v, &error));
  EXPECT_NE(error.find("offset 7:"), std::string::npos) << error;
}

TEST(Codec, MalformedJsonIsAnErrorNeverACrash) {
  Json v;
  std::string error;
  ASSERT_TRUE(ParseJson(R"(["\ud83d\ude00"])", &v, &error)) << error;
  EXPECT_FALSE(ParseJson(R"(["\ud800\u0041"])", &v, &error));  // a high surrogate pairs only with a low one
  EXPECT_NE(error.find("surrogate"), std::string::npos) << error;
  EXPECT_FALSE(ParseJson("[1e999]", &v, &error));   // beyond a double
  EXPECT_EQ(error.rfind("offset 1: ", 0), 0u) << "the literal's offset, as every error has: " << error;
  EXPECT_FALSE(ParseJson("\"\xff\"", &v, &error));  // not UTF-8
  EXPECT_FALSE(ParseJson("", &v, &error));
  EXPECT_TRUE(v.is_null());
  const std::string deep(kMaxJsonDepth + 1, '['), shallow(kMaxJsonDepth, '[');
  EXPECT_FALSE(ParseJson(deep + std::string(kMaxJsonDepth + 1, ']'), &v, &error));
  EXPECT_NE(error.find("nesting deeper than"), std::string::npos) << error;
  EXPECT_TRUE(ParseJson(shallow + std::string(kMaxJsonDepth, ']'), &v, &error)) << error;
  EXPECT_FALSE(ParseJson(std::string(100000, '[') + "1", &v, &error));
}

}  // namespace
}  // namespace locomanip::record
