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
#include "record/json_value.hpp"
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
      JsonValue v;
      std::string error;
      ASSERT_TRUE(JsonValue::Parse(json, &v, &error)) << error << "\n" << json;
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
  JsonValue v;
  std::string error;
  ASSERT_TRUE(JsonValue::Parse(json, &v, &error)) << error;
  EXPECT_EQ(v.Find("header")->Find("seq")->text(), "9223372036854775813");
  EXPECT_EQ(v.Find("header")->Find("stamp_ns")->text(), "-42");
  ASSERT_EQ(v.Find("q")->array().size(), 12u);
  EXPECT_EQ(v.Find("q")->array()[0].text(), "0.1");  // shortest float text, not 0.100000001
  EXPECT_EQ(v.Find("q")->array()[11].text(), "-2.5");
  EXPECT_TRUE(v.Find("imu_quat")->array()[0].is_null());  // NaN
  EXPECT_EQ(v.Find("foot_force")->array()[3].text(), "-7");
  EXPECT_EQ(v.Find("wireless_remote")->array()[39].text(), "255");
  std::string back;
  ASSERT_TRUE(DecodeJson(m, v, &back, &error)) << error;
  ipc::Go2State r;
  std::memcpy(&r, back.data(), sizeof(r));
  EXPECT_TRUE(std::isnan(r.imu_quat[0]));
  EXPECT_EQ(r.header.seq, s.header.seq);

  // Nested arrays and structs, and text.
  ipc::NmpcPlan plan{};
  plan.x[16][31] = 3.0;
  plan.feet[15][3][2] = -1.0;
  const std::string pj = EncodeJson(*FindMessageLayout(ipc::NmpcPlan::kTypeName), &plan);
  ASSERT_TRUE(JsonValue::Parse(pj, &v, &error)) << error;
  ASSERT_EQ(v.Find("x")->array().size(), 17u);
  ASSERT_EQ(v.Find("x")->array()[16].array().size(), 32u);
  EXPECT_EQ(v.Find("x")->array()[16].array()[31].text(), "3");
  EXPECT_EQ(v.Find("feet")->array()[15].array()[3].array()[2].text(), "-1");
  ipc::ProcessHealth h{};
  ipc::CopyText(h.name, "go2-driver");
  ipc::CopyText(h.inputs[1].name, "supervisor.status");
  h.counters[7].value = 9;
  const std::string hj = EncodeJson(*FindMessageLayout(ipc::ProcessHealth::kTypeName), &h);
  ASSERT_TRUE(JsonValue::Parse(hj, &v, &error)) << error;
  EXPECT_EQ(v.Find("name")->text(), "go2-driver");
  EXPECT_EQ(v.Find("inputs")->array()[1].Find("name")->text(), "supervisor.status");
  EXPECT_EQ(v.Find("counters")->array()[7].Find("value")->text(), "9");

  // Flattened columns, as the CSV export writes them.
  std::vector<std::pair<std::string, std::string>> flat;
  FlattenJson(v, "", &flat);
  bool found = false;
  for (const auto& [k, val] : flat) found |= k == "inputs[1].name" && val == "supervisor.status";
  EXPECT_TRUE(found);
}

TEST(Codec, JsonSchemaIsValidJsonListingEveryField) {
  for (const MessageLayout* m : AllMessageLayouts()) {
    SCOPED_TRACE(m->type_name);
    const std::string schema = JsonSchema(*m);
    JsonValue v;
    std::string error;
    ASSERT_TRUE(JsonValue::Parse(schema, &v, &error)) << error << "\n" << schema;
    EXPECT_EQ(v.Find("title")->text(), m->type_name);
    EXPECT_EQ(v.Find("x-layout-hash")->text(), LayoutHashText(m->layout_hash));
    const JsonValue* props = v.Find("properties");
    ASSERT_NE(props, nullptr);
    ASSERT_EQ(props->object().size(), m->layout->num_fields);
    for (uint32_t i = 0; i < m->layout->num_fields; ++i) {
      const FieldDesc& f = m->layout->fields[i];
      const JsonValue* p = props->Find(f.name);
      ASSERT_NE(p, nullptr) << f.name;
      EXPECT_EQ(p->Find("x-offset")->text(), std::to_string(f.offset));
    }
  }
  const std::string go2 = JsonSchema(*FindMessageLayout(ipc::Go2State::kTypeName));
  JsonValue v;
  std::string error;
  ASSERT_TRUE(JsonValue::Parse(go2, &v, &error));
  const JsonValue* q = v.Find("properties")->Find("q");
  EXPECT_EQ(q->Find("type")->text(), "array");
  EXPECT_EQ(q->Find("maxItems")->text(), "12");
  EXPECT_EQ(q->Find("x-ctype")->text(), "float32[12]");
}

TEST(Codec, DecodeNamesTheOffendingField) {
  const MessageLayout& m = *FindMessageLayout(ipc::ArmCommand::kTypeName);
  JsonValue v;
  std::string error, out;
  ipc::ArmCommand c{};
  std::string json = EncodeJson(m, &c);
  json.replace(json.find("\"tau\":[0,"), 9, "\"tau\":[\"x\",");
  ASSERT_TRUE(JsonValue::Parse(json, &v, &error)) << error;
  EXPECT_FALSE(DecodeJson(m, v, &out, &error));
  EXPECT_NE(error.find("tau[0]"), std::string::npos) << error;
  ASSERT_TRUE(JsonValue::Parse(R"({"header":{}})", &v, &error));
  EXPECT_FALSE(DecodeJson(m, v, &out, &error));
  EXPECT_NE(error.find("header.version: missing"), std::string::npos) << error;
  EXPECT_FALSE(JsonValue::Parse("{\"a\":1,}", &v, &error));
  EXPECT_NE(error.find("offset"), std::string::npos);
}

TEST(Codec, AHighSurrogatePairsOnlyWithALowOne) {
  // Found by fuzzing: "\ud800\u0041" was accepted and made a code point out of range.
  JsonValue v;
  std::string error;
  ASSERT_TRUE(JsonValue::Parse(R"(["\ud83d\ude00"])", &v, &error)) << error;
  EXPECT_FALSE(JsonValue::Parse(R"(["\ud800\u0041"])", &v, &error));
  EXPECT_NE(error.find("invalid surrogate pair"), std::string::npos) << error;
}

}  // namespace
}  // namespace locomanip::record
