// A small JSON document model and parser for the recorder's own messages (message_encoding "json"):
// `locomanip log export` flattens them to CSV and DecodeJson() (message_codec.hpp) turns them back into the
// raw shared-memory bytes. Numbers keep their source text so 64-bit integers are read exactly. Not a
// general-purpose library: no streaming, documents are expected to be small (one message).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace locomanip::record {

class JsonValue {
 public:
  enum class Kind : uint8_t { kNull, kBool, kNumber, kString, kArray, kObject };

  Kind kind() const noexcept { return kind_; }
  bool is_null() const noexcept { return kind_ == Kind::kNull; }
  bool boolean() const noexcept { return bool_; }
  double number() const noexcept { return number_; }
  const std::string& text() const noexcept { return text_; }  // string value, or a number's source text
  const std::vector<JsonValue>& array() const noexcept { return array_; }
  const std::vector<std::pair<std::string, JsonValue>>& object() const noexcept { return object_; }
  const JsonValue* Find(std::string_view key) const noexcept;  // object member, or nullptr

  // Parses one JSON document (surrounding white space allowed). False with *error = "offset N: ..."
  // otherwise.
  static bool Parse(std::string_view text, JsonValue* out, std::string* error);

 private:
  friend class JsonParser;
  Kind kind_ = Kind::kNull;
  bool bool_ = false;
  double number_ = 0;
  std::string text_;
  std::vector<JsonValue> array_;
  std::vector<std::pair<std::string, JsonValue>> object_;
};

// Appends `s` as a JSON string literal (quotes included). Bytes >= 0x80 and control characters are written as
// \u00XX, so any byte string survives a round trip through JsonValue::Parse (which maps \u0000-\u00FF back to
// single bytes).
void AppendJsonString(std::string* out, std::string_view s);

}  // namespace locomanip::record
