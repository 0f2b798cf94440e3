#include "config/loader/config_node.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace locomanip::config {

ConfigNode ConfigNode::LoadFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open configuration file");
  std::stringstream ss;
  ss << in.rdbuf();
  return LoadString(ss.str(), path);
}

ConfigNode ConfigNode::LoadString(const std::string& text, const std::string& pretend_path) {
  try {
    YAML::Node root = YAML::Load(text);
    if (!root.IsMap()) {
      throw ConfigError(pretend_path + ": the top level must be a mapping of keys to values");
    }
    return ConfigNode(root, pretend_path, "");
  } catch (const YAML::Exception& e) {
    throw ConfigError(pretend_path + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                      ": YAML syntax error: " + e.msg);
  }
}

ConfigNode::ConfigNode(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

int ConfigNode::line() const { return node_.Mark().line >= 0 ? node_.Mark().line + 1 : 0; }

std::string ConfigNode::ChildPath(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

std::string ConfigNode::ValueText() const {
  if (!node_.IsDefined() || node_.IsNull()) return "null";
  if (node_.IsScalar()) return "\"" + node_.Scalar() + "\"";
  if (node_.IsSequence()) return "a list";
  return "a mapping";
}

std::string ConfigNode::Location(int line) const {
  return line > 0 ? file_ + ":" + std::to_string(line) : file_;
}

void ConfigNode::Fail(const std::string& problem, const std::string& expected) const {
  throw ConfigError(Location(line()) + ": " + (path_.empty() ? std::string("(top level)") : path_) + ": " +
                    problem + "; expected " + expected);
}

std::string ConfigNode::KeyText(const YAML::Node& key) const {
  if (!key.IsScalar()) {
    // At the key's own line where yaml-cpp knows it; Fail would name the mapping's.
    const int l = key.Mark().line >= 0 ? key.Mark().line + 1 : line();
    throw ConfigError(Location(l) + ": " + (path_.empty() ? std::string("(top level)") : path_) +
                      ": a key is not a plain name (a list, a mapping or null); expected keys that are names");
  }
  return key.Scalar();
}

bool ConfigNode::Has(const std::string& key) const { return node_.IsMap() && node_[key].IsDefined(); }

ConfigNode ConfigNode::Required(const std::string& key) const {
  if (!node_.IsMap()) Fail("value " + ValueText() + " is not a mapping", "a mapping with key '" + key + "'");
  read_keys_.insert(key);
  YAML::Node child = node_[key];
  if (!child.IsDefined()) {
    throw ConfigError(Location(line()) + ": " + ChildPath(key) + ": required key is missing" +
                      (path_.empty() ? std::string("") : " in " + path_));
  }
  return ConfigNode(child, file_, ChildPath(key));
}

std::optional<ConfigNode> ConfigNode::Optional(const std::string& key) const {
  if (!node_.IsMap()) Fail("value " + ValueText() + " is not a mapping", "a mapping");
  read_keys_.insert(key);
  YAML::Node child = node_[key];
  if (!child.IsDefined()) return std::nullopt;
  return ConfigNode(child, file_, ChildPath(key));
}

std::vector<ConfigNode> ConfigNode::Items() const {
  if (!node_.IsSequence()) Fail("value " + ValueText() + " is not a list", "a list");
  std::vector<ConfigNode> out;
  for (std::size_t i = 0; i < node_.size(); ++i)
    out.emplace_back(node_[i], file_, path_ + "[" + std::to_string(i) + "]");
  return out;
}

std::vector<std::string> ConfigNode::Keys() const {
  if (!node_.IsMap()) Fail("value " + ValueText() + " is not a mapping", "a mapping");
  std::vector<std::string> out;
  for (auto it = node_.begin(); it != node_.end(); ++it) out.push_back(KeyText(it->first));
  return out;
}

double ConfigNode::AsDouble(double min, double max, bool min_exclusive) const {
  std::ostringstream range;
  range << "a number in " << (min_exclusive ? "(" : "[") << min << ", " << max << "]";
  if (!node_.IsScalar()) Fail("value " + ValueText() + " is not a number", range.str());
  double v;
  try {
    v = node_.as<double>();
  } catch (const YAML::Exception&) {
    Fail("value " + ValueText() + " is not a number", range.str());
  }
  if (!std::isfinite(v) || v < min || v > max || (min_exclusive && v == min))
    Fail("value " + ValueText() + " is out of range", range.str());
  return v;
}

int64_t ConfigNode::AsInt(int64_t min, int64_t max) const {
  const std::string expect = "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  if (!node_.IsScalar()) Fail("value " + ValueText() + " is not an integer", expect);
  int64_t v;
  try {
    v = node_.as<int64_t>();
  } catch (const YAML::Exception&) {
    Fail("value " + ValueText() + " is not an integer", expect);
  }
  if (v < min || v > max) Fail("value " + ValueText() + " is out of range", expect);
  return v;
}

bool ConfigNode::AsBool() const {
  if (node_.IsScalar()) {
    const std::string s = node_.Scalar();
    if (s == "true" || s == "True" || s == "yes" || s == "on") return true;
    if (s == "false" || s == "False" || s == "no" || s == "off") return false;
  }
  Fail("value " + ValueText() + " is not a boolean", "true or false");
}

std::string ConfigNode::AsString() const {
  if (!node_.IsScalar()) Fail("value " + ValueText() + " is not a string", "a string");
  return node_.Scalar();
}

std::string ConfigNode::AsEnum(const std::vector<std::string>& allowed) const {
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : " | ") + a;
  if (!node_.IsScalar()) Fail("value " + ValueText() + " is not one of the choices", "one of " + list);
  const std::string v = node_.Scalar();
  for (const auto& a : allowed)
    if (a == v) return v;
  Fail("value " + ValueText() + " is not one of the choices", "one of " + list);
}

std::vector<double> ConfigNode::AsDoubleVector(std::size_t expected_size) const {
  const std::string expect =
      expected_size ? "a list of " + std::to_string(expected_size) + " numbers" : std::string("a list of numbers");
  if (!node_.IsSequence()) Fail("value " + ValueText() + " is not a list", expect);
  if (expected_size && node_.size() != expected_size)
    Fail("list has " + std::to_string(node_.size()) + " elements", expect);
  std::vector<double> out;
  for (const auto& item : Items()) out.push_back(item.AsDouble());
  return out;
}

std::vector<int64_t> ConfigNode::AsIntVector(int64_t min, int64_t max) const {
  std::vector<int64_t> out;
  for (const auto& item : Items()) out.push_back(item.AsInt(min, max));
  return out;
}

std::vector<std::string> ConfigNode::AsStringVector() const {
  std::vector<std::string> out;
  for (const auto& item : Items()) out.push_back(item.AsString());
  return out;
}

double ConfigNode::GetDouble(const std::string& key, double fallback, double min, double max) const {
  auto c = Optional(key);
  return c ? c->AsDouble(min, max) : fallback;
}
int64_t ConfigNode::GetInt(const std::string& key, int64_t fallback, int64_t min, int64_t max) const {
  auto c = Optional(key);
  return c ? c->AsInt(min, max) : fallback;
}
bool ConfigNode::GetBool(const std::string& key, bool fallback) const {
  auto c = Optional(key);
  return c ? c->AsBool() : fallback;
}
std::string ConfigNode::GetString(const std::string& key, const std::string& fallback) const {
  auto c = Optional(key);
  return c ? c->AsString() : fallback;
}

void ConfigNode::Allow(std::initializer_list<const char*> keys) const {
  for (const char* k : keys) read_keys_.insert(k);
}

void ConfigNode::CheckNoUnknownKeys() const {
  if (!node_.IsMap()) return;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = KeyText(it->first);
    if (read_keys_.count(key) == 0) {
      std::string known;
      for (const auto& k : read_keys_) known += (known.empty() ? "" : ", ") + k;
      const int l = it->first.Mark().line >= 0 ? it->first.Mark().line + 1 : 0;
      throw ConfigError(Location(l) + ": " + ChildPath(key) + ": unknown key; expected one of: " + known);
    }
  }
}

}  // namespace locomanip::config
