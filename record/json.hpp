// The project's one JSON library: nlohmann-json (Debian's nlohmann-json3-dev, header-only), with the two
// choices every reader and writer of the project shares. Members keep their order (ordered_json: a summary is
// written in the order its fields are set, a message in declaration order, and CSV columns follow the file),
// and parsing never throws: malformed text, and text nested deeper than kMaxJsonDepth, is an error with the
// byte offset. The one hand-written JSON left is the recorder's message encoder (message_codec.cpp), kept for
// its measured speed and its float format (README.md, "JSON: one library").
#pragma once

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace locomanip::record {

using Json = nlohmann::ordered_json;

// Deeper documents are refused (their recursive readers, e.g. FlattenJson, would exhaust the stack).
inline constexpr int kMaxJsonDepth = 64;

// Parses one JSON document (surrounding white space allowed). False with *error = "offset N: what" otherwise
// (*out is then null).
bool ParseJson(std::string_view text, Json* out, std::string* error);

// Compact text ("," and ":" without spaces). Text that is not UTF-8 is written with U+FFFD in place of the
// bad bytes instead of throwing; non-finite numbers are written as null.
std::string DumpJson(const Json& json);

// A double as the --json outputs and summaries print it: 12 significant digits, integral values without a
// fraction (so 0.1 + 0.2 prints as 0.3 and 2.0 as 2, as they always have), NaN and ±Inf as null.
// `significant_digits` (1–17) other than 12: the simulator's summary keeps its 9 (6 for the objects).
Json JsonNumber(double v, int significant_digits = 12);

}  // namespace locomanip::record
