#include "tools/bench/robustness_suite.hpp"

#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "config/loader/config_node.hpp"

namespace locomanip::tools::bench {
namespace {

namespace fs = std::filesystem;

std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string StepText(const std::vector<PathStep>& path, std::size_t upto) {
  std::string out;
  for (std::size_t i = 0; i < upto && i < path.size(); ++i) {
    if (const auto* key = std::get_if<std::string>(&path[i]))
      out += (out.empty() ? "" : ".") + *key;
    else
      out += "[" + std::to_string(std::get<std::size_t>(path[i])) + "]";
  }
  return out;
}

// The node at `path` (a handle into `root`'s tree). Throws std::invalid_argument at the first missing step.
YAML::Node Walk(const YAML::Node& root, const std::vector<PathStep>& path) {
  YAML::Node cur;
  cur.reset(root);  // reset, not operator=: assignment would overwrite the referenced node's content
  for (std::size_t i = 0; i < path.size(); ++i) {
    const std::string here = StepText(path, i + 1);
    if (const auto* key = std::get_if<std::string>(&path[i])) {
      if (!cur.IsMap() || !cur[*key])
        throw std::invalid_argument(here + ": the scenario has no key '" + *key + "' there" +
                                    (i ? " (under " + StepText(path, i) + ")" : ""));
      YAML::Node next = cur[*key];
      cur.reset(next);
    } else {
      const std::size_t index = std::get<std::size_t>(path[i]);
      if (!cur.IsSequence() || index >= cur.size())
        throw std::invalid_argument(
            here + ": the scenario has no element " + std::to_string(index) +
            (cur.IsSequence() ? " (the list has " + std::to_string(cur.size()) + ")" : " (not a list)"));
      YAML::Node next = cur[index];
      cur.reset(next);
    }
  }
  return cur;
}

double AsNumber(const YAML::Node& n, const std::string& where) {
  if (!n.IsScalar())
    throw std::invalid_argument(where + ": not a number (a " + (n.IsMap() ? "mapping" : "list") + ")");
  try {
    std::size_t used = 0;
    const double v = std::stod(n.Scalar(), &used);
    if (used == n.Scalar().size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  throw std::invalid_argument(where + ": value \"" + n.Scalar() + "\" is not a number");
}

// ${config_dir} and ${suite_dir}; any other ${...} is an error.
std::string Expand(const config::ConfigNode& node, const std::string& text, const std::string& config_dir,
                   const std::string& suite_dir) {
  std::string out;
  for (std::size_t i = 0; i < text.size();) {
    if (text.compare(i, 2, "${") != 0) {
      out += text[i++];
      continue;
    }
    const auto end = text.find('}', i);
    if (end == std::string::npos) node.Fail("unterminated ${", "${config_dir} or ${suite_dir}");
    const std::string name = text.substr(i + 2, end - i - 2);
    if (name == "config_dir")
      out += config_dir;
    else if (name == "suite_dir")
      out += suite_dir;
    else
      node.Fail("unknown variable ${" + name + "}",
                "${config_dir} (the deployment's folder) or ${suite_dir}");
    i = end + 1;
  }
  return out;
}

std::string ExistingFile(const config::ConfigNode& node, const std::string& config_dir,
                         const std::string& suite_dir, const char* what) {
  std::string path = Expand(node, node.AsString(), config_dir, suite_dir);
  if (fs::path(path).is_relative()) path = (fs::path(suite_dir) / path).string();
  if (!fs::is_regular_file(path))
    node.Fail("file " + path + " does not exist", std::string("an existing ") + what);
  return fs::weakly_canonical(path).string();
}

Criterion LoadCriterion(const config::ConfigNode& n) {
  if (!n.IsMap()) n.Fail("not a mapping", "{key: NAME, equals: V} or {key: NAME, min: A, max: B}");
  Criterion c;
  c.key = n.Required("key").AsString();
  if (c.key.empty()) n.Required("key").Fail("empty key", "a key of the run's summary.json");
  if (auto eq = n.Optional("equals")) {
    if (!eq->yaml().IsScalar()) eq->Fail("not a scalar", "true, false, a number or a string");
    const std::string s = eq->yaml().Scalar();
    record::Json v = s;
    if (s == "true" || s == "false") {
      v = s == "true";
    } else {
      try {
        std::size_t used = 0;
        const double number = std::stod(s, &used);
        if (used == s.size()) v = number;
      } catch (const std::exception&) {
      }
    }
    c.equals = v;
    c.equals_text = s;
  }
  if (n.Has("min")) c.min = n.Required("min").AsDouble();
  if (n.Has("max")) c.max = n.Required("max").AsDouble();
  if (c.equals && (c.min || c.max))
    n.Fail("both equals and min/max", "either equals or a range (min and/or max)");
  if (!c.equals && !c.min && !c.max) n.Fail("no condition", "equals, min or max");
  if (c.min && c.max && *c.min > *c.max) n.Required("max").Fail("max below min " + Num(*c.min), "max >= min");
  n.CheckNoUnknownKeys();
  return c;
}

}  // namespace

std::string Criterion::Describe() const {
  if (equals) return key + " == " + equals_text;
  if (min && max) return Num(*min) + " <= " + key + " <= " + Num(*max);
  if (min) return key + " >= " + Num(*min);
  return key + " <= " + Num(*max);
}

CriterionResult CheckCriterion(const Criterion& c, const record::Json& summary) {
  CriterionResult r;
  const auto it = summary.find(c.key);
  if (it == summary.end()) {
    r.value = "missing";
    r.reason = c.key + " is not in the summary (expected " + c.Describe() + ")";
    return r;
  }
  const record::Json& v = *it;
  r.value = v.is_string() ? v.get<std::string>() : record::DumpJson(v);
  if (c.equals) {
    const record::Json& e = *c.equals;
    if (e.is_boolean())
      r.pass = v.is_boolean() && v == e;
    else if (e.is_number())
      r.pass = v.is_number() && v.get<double>() == e.get<double>();
    else
      r.pass = v.is_string() && v == e;
    if (!r.pass) r.reason = c.key + " = " + r.value + ", expected " + c.equals_text;
    return r;
  }
  const double number = v.is_number() ? v.get<double>() : NAN;
  if (!std::isfinite(number)) {
    r.reason = c.key + " = " + r.value + " is not a number (expected " + c.Describe() + ")";
    return r;
  }
  if (c.min && number < *c.min) {
    r.reason = c.key + " = " + r.value + " < min " + Num(*c.min);
    return r;
  }
  if (c.max && number > *c.max) {
    r.reason = c.key + " = " + r.value + " > max " + Num(*c.max);
    return r;
  }
  r.pass = true;
  return r;
}

std::vector<PathStep> ParseParameterPath(const std::string& path) {
  std::vector<PathStep> out;
  std::size_t i = 0;
  auto fail = [&](const std::string& what) {
    throw std::invalid_argument("parameter path \"" + path + "\", at character " + std::to_string(i + 1) +
                                ": " + what + " (expected e.g. pushes[0].force_n[1])");
  };
  if (path.empty()) fail("empty");
  while (i < path.size()) {
    if (!out.empty()) {
      if (path[i] == '.')
        ++i;
      else if (path[i] != '[')
        fail("expected '.' or '['");
    }
    if (i < path.size() && path[i] == '[') {
      const auto end = path.find(']', i);
      if (end == std::string::npos || end == i + 1) fail("unterminated or empty [index]");
      const std::string digits = path.substr(i + 1, end - i - 1);
      for (char c : digits)
        if (c < '0' || c > '9') fail("index \"" + digits + "\" is not a non-negative integer");
      if (out.empty()) fail("a path starts with a key");
      out.emplace_back(static_cast<std::size_t>(std::stoul(digits)));
      i = end + 1;
      continue;
    }
    const std::size_t start = i;
    while (i < path.size() && path[i] != '.' && path[i] != '[') {
      const char c = path[i];
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_'))
        fail(std::string("character '") + c + "'");
      ++i;
    }
    if (i == start) fail("empty key");
    out.emplace_back(path.substr(start, i - start));
  }
  return out;
}

double ParameterValue(const std::string& yaml_text, const std::vector<PathStep>& path) {
  const YAML::Node root = YAML::Load(yaml_text);
  return AsNumber(Walk(root, path), StepText(path, path.size()));
}

std::string ScenarioWithParameter(const std::string& yaml_text, const std::vector<PathStep>& path,
                                  double value) {
  YAML::Node root = YAML::Load(yaml_text);
  YAML::Node target = Walk(root, path);
  AsNumber(target, StepText(path, path.size()));  // it must be a number now, and stays one
  target = value;
  YAML::Emitter out;
  out.SetDoublePrecision(15);
  out << root;
  return std::string(out.c_str()) + "\n";
}

bool ValidSuiteName(const std::string& name) {
  if (name.empty()) return false;
  for (char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

Suite LoadSuite(const std::string& path, const std::string& config_dir) {
  const config::ConfigNode root = config::ConfigNode::LoadFile(path);
  if (!root.IsMap()) root.Fail("not a mapping", "a robustness suite (config/robustness/README.md)");
  Suite s;
  s.file = fs::weakly_canonical(path).string();
  const std::string suite_dir = fs::path(s.file).parent_path().string();
  const config::ConfigNode name = root.Required("name");
  s.name = name.AsString();
  if (!ValidSuiteName(s.name)) name.Fail("not a valid suite name", "letters, digits, '_' and '-' only");
  s.description = root.GetString("description", "");
  s.scenario =
      ExistingFile(root.Required("scenario"), config_dir, suite_dir, "scenario YAML (tools/sim/README.md)");
  s.teleop =
      ExistingFile(root.Required("teleop"), config_dir, suite_dir, "teleop script (config/teleop/README.md)");
  s.duration_s = root.Required("duration_s").AsDouble(0, 3600, /*min_exclusive=*/true);
  s.gait = root.Optional("gait") ? root.Required("gait").AsEnum({"trot", "stand"}) : "trot";
  if (auto c = root.Optional("controllers")) {
    s.controllers = c->AsStringVector();
    if (s.controllers.empty()) c->Fail("empty list", "one or more of decomposition, kinocentroidal");
    for (const auto& name_c : s.controllers)
      if (!ValidSuiteName(name_c))
        c->Fail("controller \"" + name_c + "\" is not a name", "e.g. decomposition");
  } else {
    s.controllers = {"decomposition"};
  }
  const config::ConfigNode pass = root.Required("pass");
  if (!pass.IsSequence()) pass.Fail("not a list", "a list of criteria, e.g. - {key: fell, equals: false}");
  for (const auto& item : pass.Items()) s.pass.push_back(LoadCriterion(item));
  if (s.pass.empty()) pass.Fail("no criterion", "at least one criterion (a trial without one cannot fail)");

  const std::string scenario_text = ReadText(s.scenario);
  if (auto b = root.Optional("bisect")) {
    Bisection bi;
    const config::ConfigNode param = b->Required("parameter");
    bi.parameter = param.AsString();
    try {
      bi.path = ParseParameterPath(bi.parameter);
      (void)ParameterValue(scenario_text, bi.path);
    } catch (const std::invalid_argument& e) {
      param.Fail(std::string(e.what()) + " in " + s.scenario, "a path to a number of the scenario YAML");
    } catch (const YAML::Exception& e) {
      param.Fail(std::string("the scenario ") + s.scenario + " is not valid YAML: " + e.what(),
                 "a scenario YAML");
    }
    if (auto r = b->Optional("report_as")) {
      bi.report_name = r->Required("name").AsString();
      bi.report_scale = r->GetDouble("scale", 1.0);
      if (!ValidSuiteName(bi.report_name)) r->Required("name").Fail("not a name", "e.g. impulse_Ns");
      r->CheckNoUnknownKeys();
    } else {
      bi.report_name = bi.parameter;
    }
    bi.low = b->Required("low").AsDouble();
    bi.high = b->Required("high").AsDouble();
    if (!(bi.high > bi.low)) b->Required("high").Fail("not above low " + Num(bi.low), "high > low");
    bi.resolution = b->Required("resolution").AsDouble(0, bi.high - bi.low, /*min_exclusive=*/true);
    bi.check_low = b->GetBool("check_low", true);
    bi.verify_below = static_cast<int>(b->GetInt("verify_below", 3, 0, 20));
    b->CheckNoUnknownKeys();
    s.bisect = bi;
  }
  root.CheckNoUnknownKeys();
  s.fingerprint = Fnv1aHex(ReadText(s.file) + '\0' + scenario_text + '\0' + ReadText(s.teleop));
  return s;
}

BisectionState PlanBisection(const Bisection& b, const std::function<std::optional<bool>(double)>& known) {
  BisectionState st;
  st.lo = b.low;
  st.hi = b.high;
  if (b.check_low) {
    const auto r = known(b.low);
    if (!r) {
      st.next_value = b.low;
      return st;
    }
    ++st.trials;
    if (!*r) {
      st.low_failed = st.failure_seen = st.done = true;
      st.hi = b.low;
      return st;
    }
  }
  while (st.hi - st.lo > b.resolution) {
    const double mid = st.lo + (st.hi - st.lo) / 2;
    const auto r = known(mid);
    if (!r) {
      st.next_value = mid;
      return st;
    }
    ++st.trials;
    if (*r) {
      st.lo = mid;
    } else {
      st.hi = mid;
      st.failure_seen = true;
    }
  }
  for (int k = 1; k <= b.verify_below && st.lo > b.low; ++k) {
    const double v = b.low + (st.lo - b.low) * k / (b.verify_below + 1);
    const auto r = known(v);
    if (!r) {
      st.next_value = v;
      return st;
    }
    ++st.trials;
    if (!*r) st.monotonic = false;
  }
  st.done = true;
  return st;
}

int BisectionTrialCount(const Bisection& b) {
  int n = (b.check_low ? 1 : 0) + b.verify_below;
  for (double width = b.high - b.low; width > b.resolution; width /= 2) ++n;
  return n;
}

std::string Fnv1aHex(const std::string& text, uint64_t seed) {
  uint64_t h = seed;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char buf[24];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace locomanip::tools::bench
