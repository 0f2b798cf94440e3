#include "record/json.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>

namespace locomanip::record {
namespace {

struct TooDeep {};

// "[json.exception.parse_error.101] parse error at line 1, column 8: syntax error ..." → from "syntax error".
std::string ParseErrorText(const nlohmann::json::parse_error& e) {
  std::string what = e.what();
  if (const auto at = what.find("] "); at != std::string::npos) what.erase(0, at + 2);
  return "offset " + std::to_string(e.byte > 0 ? e.byte - 1 : 0) + ": " + what;
}

// "[json.exception.out_of_range.406] number overflow parsing '1e999'" carries no position: the offset is
// where that literal first stands in the text (every error names its offset, as ParseJson promises).
std::string OutOfRangeText(const nlohmann::json::out_of_range& e, std::string_view text) {
  std::string what = e.what();
  if (const auto at = what.find("] "); at != std::string::npos) what.erase(0, at + 2);
  std::size_t offset = 0;
  if (const auto open = what.find(" '"); open != std::string::npos) {
    const auto close = what.rfind('\'');
    if (close > open + 2) {
      const auto found = text.find(std::string_view(what).substr(open + 2, close - open - 2));
      if (found != std::string_view::npos) offset = found;
    }
  }
  return "offset " + std::to_string(offset) + ": " + what;
}

}  // namespace

bool ParseJson(std::string_view text, Json* out, std::string* error) {
  *out = nullptr;
  const Json::parser_callback_t depth_check = [](int depth, Json::parse_event_t event, Json&) {
    if ((event == Json::parse_event_t::object_start || event == Json::parse_event_t::array_start) &&
        depth >= kMaxJsonDepth)
      throw TooDeep{};
    return true;
  };
  try {
    *out = Json::parse(text.begin(), text.end(), depth_check);
    return true;
  } catch (const nlohmann::json::parse_error& e) {
    *error = ParseErrorText(e);
  } catch (const TooDeep&) {
    *error = "nesting deeper than " + std::to_string(kMaxJsonDepth) + " levels";
  } catch (const nlohmann::json::out_of_range& e) {  // a number too large for a double
    *error = OutOfRangeText(e, text);
  } catch (const std::exception& e) {  // bad_alloc
    *error = "offset 0: " + std::string(e.what());
  }
  *out = nullptr;
  return false;
}

std::string DumpJson(const Json& json) {
  return json.dump(-1, ' ', false, Json::error_handler_t::replace);
}

Json JsonNumber(double v, int significant_digits) {
  if (!std::isfinite(v)) return nullptr;
  const int digits = std::clamp(significant_digits, 1, 17);
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.*g", digits, v);
  const double rounded = std::strtod(buf, nullptr);
  // %.Ng prints an integral value below 10^N without a fraction: keep it an integer so it prints the same.
  if (std::fabs(rounded) < std::pow(10.0, digits) && rounded == std::trunc(rounded) &&
      !(rounded == 0 && std::signbit(rounded)))
    return static_cast<int64_t>(rounded);
  return rounded;
}

}  // namespace locomanip::record
