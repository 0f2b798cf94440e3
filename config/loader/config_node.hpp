// Validated YAML reading. A ConfigNode is a yaml-cpp node plus where it came from (file, key path); every accessor
// checks presence, type and range itself — yaml-cpp 0.7 reports a missing key only as "bad conversion" — and throws
// ConfigError with the file, line, key path, the offending value and what was expected, e.g.
//   config/sim.yaml:14: processes[1].rate_hz: value "fast" is not a number; expected a number in (0, 5000]
// After reading a mapping, call CheckNoUnknownKeys() so a misspelt key is an error, not a silent default.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <limits>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace locomanip::config {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ConfigNode {
 public:
  // Parses a file; a YAML syntax error becomes a ConfigError with line and column.
  static ConfigNode LoadFile(const std::string& path);
  static ConfigNode LoadString(const std::string& text, const std::string& pretend_path);

  ConfigNode(YAML::Node node, std::string file, std::string path);

  const std::string& file() const { return file_; }
  const std::string& key_path() const { return path_; }
  int line() const;  // 1-based, 0 if unknown
  const YAML::Node& yaml() const { return node_; }

  bool Has(const std::string& key) const;
  bool IsMap() const { return node_.IsMap(); }
  bool IsSequence() const { return node_.IsSequence(); }

  // Child access. Required() throws when the key is missing.
  ConfigNode Required(const std::string& key) const;
  std::optional<ConfigNode> Optional(const std::string& key) const;
  std::vector<ConfigNode> Items() const;  // elements of a sequence (throws if not a sequence)
  std::vector<std::string> Keys() const;  // keys of a mapping, in file order

  // Scalars. `what` overrides the expectation text in errors.
  double AsDouble(double min = -std::numeric_limits<double>::infinity(),
                  double max = std::numeric_limits<double>::infinity(), bool min_exclusive = false) const;
  int64_t AsInt(int64_t min = std::numeric_limits<int64_t>::min(),
                int64_t max = std::numeric_limits<int64_t>::max()) const;
  bool AsBool() const;
  std::string AsString() const;
  std::string AsEnum(const std::vector<std::string>& allowed) const;
  std::vector<double> AsDoubleVector(std::size_t expected_size = 0) const;  // 0: any size
  std::vector<int64_t> AsIntVector(int64_t min, int64_t max) const;
  std::vector<std::string> AsStringVector() const;

  // Convenience: child scalar with a default when absent.
  double GetDouble(const std::string& key, double fallback, double min = -std::numeric_limits<double>::infinity(),
                   double max = std::numeric_limits<double>::infinity()) const;
  int64_t GetInt(const std::string& key, int64_t fallback, int64_t min = std::numeric_limits<int64_t>::min(),
                 int64_t max = std::numeric_limits<int64_t>::max()) const;
  bool GetBool(const std::string& key, bool fallback) const;
  std::string GetString(const std::string& key, const std::string& fallback) const;

  // Marks keys as known; CheckNoUnknownKeys() throws naming the first key not read or declared.
  void Allow(std::initializer_list<const char*> keys) const;
  void CheckNoUnknownKeys() const;

  [[noreturn]] void Fail(const std::string& problem, const std::string& expected) const;

 private:
  std::string ChildPath(const std::string& key) const;
  std::string ValueText() const;
  std::string Location(int line) const;  // "file:line", or "file" when the line is unknown (0)
  // The text of one of this mapping's keys; a key that is not a scalar is a ConfigError, not yaml-cpp's
  // TypedBadConversion (which escaped every caller and aborted the supervisor; found by fuzzing).
  std::string KeyText(const YAML::Node& key) const;
  YAML::Node node_;
  std::string file_;
  std::string path_;
  mutable std::set<std::string> read_keys_;
};

}  // namespace locomanip::config
