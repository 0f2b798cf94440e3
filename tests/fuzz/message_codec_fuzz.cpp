// fuzz_message_codec: what reads a recorded message's JSON, untrusted bytes from a file: ParseJson
// (record/json.hpp, nlohmann-json with the project's depth limit and error text), DecodeJson
// (message_codec.hpp: JSON -> the raw message bytes, used by replay and `locomanip log`) and FlattenJson
// (`log export --csv`). Input: any bytes. Properties (beyond no crash / no sanitizer report):
//   1. ParseJson fails with an "offset N: ..." or "nesting deeper ..." message, or succeeds; it never throws.
//   2. Text round trip (documented): the input's bytes up to the first NUL, as a LogEvent's text (80 bytes),
//   go
//      through EncodeJson -> ParseJson -> DecodeJson unchanged (bytes >= 0x80 are written as \u00XX).
//   3. For every message layout that DecodeJson accepts the document with, EncodeJson of the bytes parses
//      and decodes again to the same bytes (the recorder's JSON -> bytes -> JSON is stable); with a \u0000
//      in the document (text after a NUL is dropped, a documented lossy corner) from the second round on.
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "ipc/messages/system.hpp"
#include "record/json.hpp"
#include "record/message_codec.hpp"
#include "record/message_layout.hpp"
#include "tests/fuzz/fuzz_common.hpp"

namespace {

using namespace locomanip::record;

void CheckTextRoundTrip(std::string_view text) {
  locomanip::ipc::LogEvent e{};
  const std::size_t n = std::min(strnlen(text.data(), text.size()), sizeof(e.text) - 1);
  std::memcpy(e.text, text.data(), n);
  const MessageLayout& layout = *FindMessageLayout(locomanip::ipc::LogEvent::kTypeName);
  const std::string json = EncodeJson(layout, &e);
  Json v;
  std::string error, bytes;
  FUZZ_CHECK(ParseJson(json, &v, &error), "EncodeJson output does not parse: %s", error.c_str());
  FUZZ_CHECK(DecodeJson(layout, v, &bytes, &error), "EncodeJson output does not decode: %s", error.c_str());
  FUZZ_CHECK(bytes.size() == sizeof(e) && std::memcmp(bytes.data(), &e, sizeof(e)) == 0,
             "text round trip changed a %zu-byte text", n);
}

void CheckStable(const MessageLayout& layout, const Json& doc, bool has_nul_escape) {
  std::string bytes, why, error;
  if (!DecodeJson(layout, doc, &bytes, &why)) return;
  FUZZ_CHECK(bytes.size() == layout.size, "%s: DecodeJson gave %zu bytes, layout has %u", layout.type_name,
             bytes.size(), layout.size);
  Json again;
  FUZZ_CHECK(ParseJson(EncodeJson(layout, bytes.data()), &again, &error),
             "%s: EncodeJson output does not parse: %s", layout.type_name, error.c_str());
  std::string bytes2;
  FUZZ_CHECK(DecodeJson(layout, again, &bytes2, &why), "%s: EncodeJson output does not decode: %s",
             layout.type_name, why.c_str());
  // Documented lossy corner (message_codec.hpp): text after a NUL in a char field is not encoded. A NUL
  // reaches a string only through the \u0000 escape; with one in the document, only stability is checked.
  if (has_nul_escape) {
    Json third;
    std::string bytes3;
    FUZZ_CHECK(ParseJson(EncodeJson(layout, bytes2.data()), &third, &error), "%s: does not parse",
               layout.type_name);
    FUZZ_CHECK(DecodeJson(layout, third, &bytes3, &why), "%s: does not decode", layout.type_name);
    bytes.swap(bytes2);  // compare round 2 with round 3
    bytes2.swap(bytes3);
  }
  size_t at = 0;
  while (at < bytes.size() && bytes[at] == bytes2[at]) ++at;
  FUZZ_CHECK(bytes == bytes2, "%s: JSON -> bytes -> JSON -> bytes differs first at byte %zu%s",
             layout.type_name, at, has_nul_escape ? " (after one normalising round)" : "");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  CheckTextRoundTrip(text);  // property 2

  // Property 1.
  Json doc;
  std::string error;
  if (!ParseJson(text, &doc, &error)) {
    FUZZ_CHECK(error.rfind("offset ", 0) == 0 || error.rfind("nesting deeper", 0) == 0,
               "error without offset: '%s'", error.c_str());
    return 0;
  }
  std::vector<std::pair<std::string, std::string>> columns;
  FlattenJson(doc, "", &columns);

  // Property 3.
  if (!doc.is_object()) return 0;
  const bool has_nul_escape = text.find("\\u0000") != std::string_view::npos;
  for (const MessageLayout* layout : AllMessageLayouts()) CheckStable(*layout, doc, has_nul_escape);
  return 0;
}
