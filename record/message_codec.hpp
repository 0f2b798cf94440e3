// Recorded messages are JSON (MCAP message_encoding "json", schema_encoding "jsonschema"), produced from the
// field tables (message_layout.hpp), so PlotJuggler and Foxglove decode them without any plugin. The raw
// shared-memory bytes stay recoverable: DecodeJson() rebuilds them exactly from the JSON and the table whose
// layout hash the channel's metadata names (README.md has the encoding rules and their two lossy corners:
// NaN/Inf and text after a NUL).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "record/json.hpp"
#include "record/message_layout.hpp"

namespace locomanip::record {

// One message's bytes (layout.size of them) as a JSON object, fields in declaration order. Integers exact,
// floats in the shortest form that reads back to the same value, non-finite floats as null, char arrays as
// strings (up to the first NUL), other arrays as (nested) JSON arrays, nested structs as objects.
std::string EncodeJson(const MessageLayout& layout, const void* bytes);
void EncodeJson(const MessageLayout& layout, const void* bytes, std::string* out);  // appends

// The JSON Schema (draft 2020-12) of EncodeJson()'s output, with the C type and offset of every field
// ("x-ctype", "x-offset") and the layout identity ("x-layout-hash", "x-size", "x-version").
std::string JsonSchema(const MessageLayout& layout);

// Back from JSON to the raw message bytes (*out resized to layout.size). null → quiet NaN for floats; text is
// NUL-padded. False with *error naming the field when a member is missing, of the wrong type or out of range.
bool DecodeJson(const MessageLayout& layout, const Json& json, std::string* out, std::string* error);

// "0x" + 16 hex digits, the form the channel metadata stores the layout hash in.
std::string LayoutHashText(uint64_t hash);

// Flattens any JSON value to (column, text) pairs: objects by "a.b", arrays by "a[3]", strings unquoted, null
// as the empty string. Used by `locomanip log export --csv`.
void FlattenJson(const Json& value, const std::string& prefix,
                 std::vector<std::pair<std::string, std::string>>* out);

}  // namespace locomanip::record
