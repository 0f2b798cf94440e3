// fuzz_json_value: the recorder's JSON reader (record/json_value.hpp, JsonValue::Parse) and what reads
// its documents: DecodeJson (message_codec.hpp: JSON -> the raw message bytes, used by replay and
// `locomanip log`) and FlattenJson (`log export --csv`). Input: any bytes.
// Properties (beyond no crash / no sanitizer report):
//   1. Parse fails with an "offset N: ..." message or succeeds; it never throws.
//   2. AppendJsonString round trip (documented): the input taken as a byte string, written as a JSON string
//      literal, parses back to exactly those bytes.
//   3. For every message layout that DecodeJson accepts the document with, EncodeJson of the bytes parses
//      and decodes again to the same bytes (the recorder's JSON -> bytes -> JSON is stable); with a \u0000
//      in the document (text after a NUL is dropped, a documented lossy corner) from the second round on.
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "record/json_value.hpp"
#include "record/message_codec.hpp"
#include "record/message_layout.hpp"
#include "tests/fuzz/fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace locomanip::record;
  const std::string_view text(reinterpret_cast<const char*>(data), size);

  // Property 2.
  {
    std::string literal;
    AppendJsonString(&literal, text);
    JsonValue v;
    std::string error;
    FUZZ_CHECK(JsonValue::Parse(literal, &v, &error), "AppendJsonString output does not parse: %s", error.c_str());
    FUZZ_CHECK(v.kind() == JsonValue::Kind::kString && v.text() == text,
               "AppendJsonString round trip changed a %zu-byte string", size);
  }

  // Property 1.
  JsonValue doc;
  std::string error;
  if (!JsonValue::Parse(text, &doc, &error)) {
    FUZZ_CHECK(error.rfind("offset ", 0) == 0, "error without offset: '%s'", error.c_str());
    return 0;
  }
  std::vector<std::pair<std::string, std::string>> columns;
  FlattenJson(doc, "", &columns);

  // Property 3.
  if (doc.kind() != JsonValue::Kind::kObject) return 0;
  for (const MessageLayout* layout : AllMessageLayouts()) {
    std::string bytes, why;
    if (!DecodeJson(*layout, doc, &bytes, &why)) continue;
    FUZZ_CHECK(bytes.size() == layout->size, "%s: DecodeJson gave %zu bytes, layout has %u", layout->type_name,
               bytes.size(), layout->size);
    const std::string json = EncodeJson(*layout, bytes.data());
    JsonValue again;
    FUZZ_CHECK(JsonValue::Parse(json, &again, &error), "%s: EncodeJson output does not parse: %s",
               layout->type_name, error.c_str());
    std::string bytes2;
    FUZZ_CHECK(DecodeJson(*layout, again, &bytes2, &why), "%s: EncodeJson output does not decode: %s",
               layout->type_name, why.c_str());
    // Documented lossy corner (message_codec.hpp): text after a NUL in a char field is not encoded. A NUL
    // reaches a string only through the \u0000 escape; with one in the document, only stability is checked.
    const bool has_nul_escape = text.find("\\u0000") != std::string_view::npos;
    const std::string* reference = &bytes;
    std::string bytes3;
    if (has_nul_escape) {
      JsonValue third;
      FUZZ_CHECK(JsonValue::Parse(EncodeJson(*layout, bytes2.data()), &third, &error), "%s: does not parse",
                 layout->type_name);
      FUZZ_CHECK(DecodeJson(*layout, third, &bytes3, &why), "%s: does not decode", layout->type_name);
      bytes.swap(bytes2);  // compare round 2 with round 3
      bytes2.swap(bytes3);
    }
    size_t at = 0;
    while (at < reference->size() && (*reference)[at] == bytes2[at]) ++at;
    FUZZ_CHECK(*reference == bytes2, "%s: JSON -> bytes -> JSON -> bytes differs first at byte %zu%s",
               layout->type_name, at, has_nul_escape ? " (after one normalising round)" : "");
  }
  return 0;
}
