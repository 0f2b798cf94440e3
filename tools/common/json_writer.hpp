// A streaming front end to nlohmann-json (record/json.hpp, the project's one JSON library) for the CLI's
// --json outputs, summaries and campaign records: BeginObject().Field("a", 1).Key("b").BeginArray()... builds
// an ordered_json (members in the order written), str() is its compact text (DumpJson). Doubles print with 12
// significant digits (JsonNumber), non-finite ones as null, as these files always have.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "record/json.hpp"

namespace locomanip::tools {

class JsonWriter {
 public:
  using Json = record::Json;

  JsonWriter& BeginObject() { return Open(Json::object()); }
  JsonWriter& EndObject() { return Close(); }
  JsonWriter& BeginArray() { return Open(Json::array()); }
  JsonWriter& EndArray() { return Close(); }
  JsonWriter& Key(const std::string& k) {
    key_ = k;
    return *this;
  }
  JsonWriter& Value(const std::string& s) { return Put(s); }
  JsonWriter& Value(const char* s) { return Put(std::string(s)); }
  JsonWriter& Value(bool b) { return Put(b); }
  JsonWriter& Value(double d) { return Put(record::JsonNumber(d)); }
  JsonWriter& Value(int64_t i) { return Put(i); }
  JsonWriter& Value(uint64_t i) { return Put(i); }
  JsonWriter& Value(int i) { return Put(static_cast<int64_t>(i)); }
  JsonWriter& Value(uint32_t i) { return Put(static_cast<uint64_t>(i)); }
  JsonWriter& Null() { return Put(nullptr); }
  // A value built elsewhere (e.g. the members of another summary), written as it is.
  JsonWriter& Value(const Json& j) { return Put(j); }
  template <class T>
  JsonWriter& Field(const std::string& k, const T& v) {
    Key(k);
    return Value(v);
  }

  // The document written so far (a whole value once every Begin has its End).
  const Json& json() const { return open_.empty() ? root_ : open_.front(); }
  std::string str() const { return record::DumpJson(json()); }

 private:
  // Open containers are kept by value and moved into their parent when closed: a reference into an
  // ordered_json would not survive the parent's next insertion.
  JsonWriter& Open(Json container) {
    open_.push_back(std::move(container));
    keys_.push_back(std::move(key_));
    key_.clear();
    return *this;
  }
  JsonWriter& Close() {
    Json done = std::move(open_.back());
    open_.pop_back();
    key_ = std::move(keys_.back());
    keys_.pop_back();
    return Put(std::move(done));
  }
  JsonWriter& Put(Json v) {
    if (open_.empty()) {
      root_ = std::move(v);
    } else if (open_.back().is_array()) {
      open_.back().push_back(std::move(v));
    } else {
      open_.back()[key_] = std::move(v);
    }
    key_.clear();
    return *this;
  }

  Json root_;
  std::vector<Json> open_;
  std::vector<std::string> keys_;  // the key each open container goes under in its parent
  std::string key_;
};

}  // namespace locomanip::tools
