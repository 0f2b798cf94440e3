#include "daemon/supervisor/deployment_config.hpp"

#include <cstdlib>
#include <filesystem>
#include <regex>
#include <set>
#include <sstream>

#include "config/loader/config_node.hpp"

namespace locomanip::daemon {

using config::ConfigNode;

namespace {

using Variables = std::map<std::string, std::string>;

// A substituted value longer than this is refused: each default may use the earlier ones, so without a bound 30
// lines of `variables:` doubled to 16 GiB (found by fuzzing). Paths and arguments are far shorter.
constexpr std::size_t kMaxSubstitutedLength = 1u << 16;

// Replaces ${name} by its value; an undeclared name is an error at that key.
std::string Substitute(const ConfigNode& where, const std::string& text, const Variables& vars) {
  std::string out;
  std::size_t i = 0;
  while (i < text.size()) {
    const std::size_t open = text.find("${", i);
    if (open == std::string::npos) {
      out += text.substr(i);
      break;
    }
    const std::size_t close = text.find('}', open);
    if (close == std::string::npos) where.Fail("unterminated ${ in \"" + text + "\"", "${name}");
    const std::string name = text.substr(open + 2, close - open - 2);
    auto it = vars.find(name);
    if (it == vars.end()) {
      std::string known;
      for (const auto& [k, v] : vars) known += (known.empty() ? "" : ", ") + k;
      where.Fail("variable ${" + name + "} is not declared", "one of the variables: section's names (" + known + ")");
    }
    if (out.size() + (open - i) + it->second.size() > kMaxSubstitutedLength)
      where.Fail("substituting ${" + name + "} makes the value longer than " +
                     std::to_string(kMaxSubstitutedLength) + " characters",
                 "a value that expands to a path or an argument");
    out += text.substr(i, open - i) + it->second;
    i = close + 1;
  }
  return out;
}

// `cpus:` is a list ([0, 1]) or a text that may use the variables ("${nmpc_cpus}"): "0,1", or "" for no
// affinity. The text form lets one deployment run pinned or not: `bench terrain --clock wall` pins the NMPC to a
// CPU of its own (tools/bench/README.md: unpinned, the simulator shared its core and cost the baseline
// iterations), while the lockstep campaigns, whose episodes run in parallel, stay unpinned.
std::vector<int> ParseCpus(const ConfigNode& n, const Variables& vars) {
  std::vector<int> out;
  if (n.IsSequence()) {
    for (int64_t c : n.AsIntVector(0, 1023)) out.push_back(static_cast<int>(c));
    return out;
  }
  const std::string text = Substitute(n, n.AsString(), vars);
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    char* end = nullptr;
    const long c = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || end == item.c_str() || *end != '\0' || c < 0 || c > 1023)
      n.Fail("\"" + text + "\" is not a list of CPU numbers", "a list like [0, 1], or a text \"0,1\" (\"\": no affinity)");
    out.push_back(static_cast<int>(c));
  }
  return out;
}

// A scalar that may name variables (fifo_priority: "${rt_fifo_drivers}", so `locomanip bench rt` can give the
// simulation deployment the robot's settings with --var): substituted, then read as an integer in [lo, hi].
int64_t IntWithVariables(const ConfigNode& n, const std::string& key, int64_t fallback, int64_t lo,
                         int64_t hi, const Variables& vars) {
  const auto v = n.Optional(key);
  if (!v) return fallback;
  if (v->AsString().find("${") == std::string::npos)
    return n.GetInt(key, fallback, lo, hi);  // its own message
  const std::string text = Substitute(*v, v->AsString(), vars);
  char* end = nullptr;
  const long long x = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || x < lo || x > hi)
    v->Fail("\"" + text + "\" is not an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]",
            "an integer, or a variable that holds one");
  return x;
}

// A channel bound that may name a variable (max_age_ms: "${key_channel_ms}": `locomanip bench faults
// --robot-bounds` runs the simulation with the robot's 20 ms): substituted, then a number in (lo, hi].
double MaxAgeWithVariables(const ConfigNode& v, double lo, double hi, const Variables& vars) {
  if (v.AsString().find("${") == std::string::npos) return v.AsDouble(lo, hi, true);  // its own message
  const std::string text = Substitute(v, v.AsString(), vars);
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !(x > lo && x <= hi))
    v.Fail("\"" + text + "\" is not a number in (" + std::to_string(static_cast<int64_t>(lo)) + ", " +
               std::to_string(static_cast<int64_t>(hi)) + "]",
           "a number, or a variable that holds one");
  return x;
}

bool BoolWithVariables(const ConfigNode& n, const std::string& key, bool fallback, const Variables& vars) {
  const auto v = n.Optional(key);
  if (!v) return fallback;
  if (v->AsString().find("${") == std::string::npos) return v->AsBool();  // YAML's own forms (yes, on, …)
  const std::string text = Substitute(*v, v->AsString(), vars);
  if (text == "true") return true;
  if (text == "false") return false;
  v->Fail("\"" + text + "\" is not a boolean", "true or false, or a variable that holds one");
}

runtime::RtSettings ParseRt(const ConfigNode& n, bool strict, const Variables& vars) {
  runtime::RtSettings rt;
  rt.strict = strict;
  rt.lock_memory = BoolWithVariables(n, "lock_memory", false, vars);
  rt.fifo_priority = static_cast<int>(IntWithVariables(n, "fifo_priority", 0, 0, 99, vars));
  if (auto cpus = n.Optional("cpus")) rt.cpus = ParseCpus(*cpus, vars);
  rt.timer_slack_ns = n.GetInt("timer_slack_ns", -1, -1, 10'000'000);
  rt.keep_heap = n.GetBool("keep_heap", true);
  n.CheckNoUnknownKeys();
  return rt;
}

// `black_box:` of the supervisor section. Every latest-value channel needs (seconds + after_s)·rate slots of its
// message size; a memory bound that cannot even hold the supervisor's own status and one health record for the
// window is refused here with the numbers (a bound merely too small for every channel leaves some out, logged).
BlackBoxConfig ParseBlackBox(const ConfigNode& n, double supervisor_rate_hz, const Variables& vars) {
  BlackBoxConfig b;
  b.seconds = n.GetDouble("seconds", b.seconds, 0, 600);
  b.after_s = n.GetDouble("after_s", b.after_s, 0, 60);
  if (auto dir = n.Optional("dir")) {
    b.dir = Substitute(*dir, dir->AsString(), vars);
    if (b.dir.empty()) dir->Fail("value \"\" is not a directory", "a directory path (created if missing)");
  }
  b.max_mb = n.GetDouble("max_mb", b.max_mb, 1, 4096);
  b.ring_messages = static_cast<int>(n.GetInt("ring_messages", b.ring_messages, 16, 1'000'000));
  b.keep = static_cast<int>(n.GetInt("keep", b.keep, 1, 100'000));
  b.zstd_level = static_cast<int>(n.GetInt("zstd_level", b.zstd_level, 1, 19));
  // The smallest useful bound: a SupervisorStatus (352 B) and a ProcessHealth (792 B) history for the window.
  const double minimum_mb = (b.seconds + b.after_s) * supervisor_rate_hz * (352 + 792) / 1e6;
  if (b.seconds > 0 && b.max_mb < minimum_mb) {
    std::ostringstream want;
    want << "at least " << minimum_mb << " MB for " << b.seconds + b.after_s << " s at " << supervisor_rate_hz
         << " Hz (or fewer seconds)";
    const std::string problem = "max_mb " + std::to_string(b.max_mb) + " cannot hold the supervisor's own channels";
    if (n.Has("max_mb")) n.Required("max_mb").Fail(problem, want.str());
    n.Fail(problem + " (default max_mb)", want.str());
  }
  n.CheckNoUnknownKeys();
  return b;
}

ProcessConfig ParseProcess(const ConfigNode& n, bool strict, const Variables& vars) {
  ProcessConfig p;
  p.name = n.Required("name").AsString();
  static const std::regex kName("[a-z0-9][a-z0-9-]{0,30}");
  if (!std::regex_match(p.name, kName))
    n.Required("name").Fail("value \"" + p.name + "\" is not a valid process name",
                            "1-31 characters of a-z, 0-9 and '-', starting with a letter or digit");
  p.executable = Substitute(n.Required("executable"), n.Required("executable").AsString(), vars);
  if (auto a = n.Optional("args")) {
    for (const auto& item : a->Items()) p.args.push_back(Substitute(item, item.AsString(), vars));
  }
  p.rate_hz = n.GetDouble("rate_hz", 0, 0, 10'000);
  p.rank = static_cast<int>(n.GetInt("rank", 0, 0, 7));
  p.critical = n.GetBool("critical", true);
  if (auto f = n.Optional("fault_response")) p.settle_on_fault = f->AsEnum({"damp", "settle"}) == "settle";
  p.clock_master = n.GetBool("clock_master", false);
  if (auto r = n.Optional("restart")) {
    const std::string pol =
        r->Has("policy") ? r->Required("policy").AsEnum({"never", "on-failure", "always"}) : "on-failure";
    p.restart = pol == "never" ? RestartPolicy::kNever : pol == "always" ? RestartPolicy::kAlways
                                                                         : RestartPolicy::kOnFailure;
    p.max_restarts = static_cast<int>(r->GetInt("max_restarts", 3, 0, 1000));
    p.restart_window_s = r->GetDouble("window_s", 60, 0.1, 86400);
    p.backoff_s = r->GetDouble("backoff_s", 0.2, 0, 60);
    p.backoff_max_s = r->GetDouble("backoff_max_s", 5, 0, 600);
    r->CheckNoUnknownKeys();
  }
  if (auto rt = n.Optional("rt")) {
    p.rt = ParseRt(*rt, strict, vars);
  } else {
    p.rt.strict = strict;
  }
  if (auto chans = n.Optional("channels")) {
    for (const auto& c : chans->Items()) {
      KeyChannel k;
      k.name = c.Required("name").AsString();
      k.max_age_ns =
          static_cast<int64_t>(MaxAgeWithVariables(c.Required("max_age_ms"), 0, 60'000, vars) * 1e6);
      c.CheckNoUnknownKeys();
      p.channels.push_back(k);
    }
  }
  n.CheckNoUnknownKeys();
  return p;
}

DeploymentConfig Parse(const ConfigNode& root, const VariableOverrides& overrides) {
  DeploymentConfig d;
  d.source_path = root.file();
  // Predefined: the directory of the deployment file, so a deployment can name its scenarios and configs relative
  // to itself wherever it is run from.
  d.variables["config_dir"] =
      std::filesystem::absolute(std::filesystem::path(root.file())).parent_path().lexically_normal().string();
  if (auto vars = root.Optional("variables")) {
    for (const auto& key : vars->Keys()) {
      if (key == "config_dir")
        vars->Required(key).Fail("variable config_dir is predefined", "another name (config_dir is the directory "
                                                                     "of this file)");
      // A default may use the variables declared before it (and ${config_dir}).
      d.variables[key] = Substitute(vars->Required(key), vars->Required(key).AsString(), d.variables);
    }
  }
  for (const auto& [k, v] : overrides) {
    if (d.variables.count(k) == 0 || k == "config_dir") {
      std::string known;
      for (const auto& [name, value] : d.variables) known += (known.empty() ? "" : ", ") + name;
      throw config::ConfigError(root.file() + ": --var " + k + "=" + v + ": the file declares no variable '" + k +
                                "'; expected one of: " + (known.empty() ? std::string("(none)") : known));
    }
    d.variables[k] = v;
  }
  d.stack = root.GetString("stack", "main");
  static const std::regex kStack("[A-Za-z0-9_]{1,24}");
  if (!std::regex_match(d.stack, kStack))
    root.Required("stack").Fail("value \"" + d.stack + "\" is not a valid stack name", "1-24 of A-Z a-z 0-9 _");
  d.mode = root.Required("mode").AsEnum({"simulation", "production"}) == "production" ? DeploymentMode::kProduction
                                                                                      : DeploymentMode::kSimulation;
  const bool strict = d.mode == DeploymentMode::kProduction;
  if (auto c = root.Optional("clock")) {
    d.clock = c->AsEnum({"wall", "lockstep"}) == "lockstep" ? ClockKind::kLockstep : ClockKind::kWall;
  }
  d.lockstep_rate_factor = root.GetDouble("lockstep_rate_factor", 0, 0, 1000);
  d.max_clock_skew_ms = root.GetDouble("max_clock_skew_ms", d.max_clock_skew_ms, 0, 10000);
  if (auto s = root.Optional("supervisor")) {
    SupervisorConfig& c = d.supervisor;
    c.rate_hz = s->GetDouble("rate_hz", c.rate_hz, 1, 1000);
    c.startup_timeout_s = s->GetDouble("startup_timeout_s", c.startup_timeout_s, 0.1, 600);
    c.hang_timeout_s = s->GetDouble("hang_timeout_s", c.hang_timeout_s, 0.01, 60);
    c.rate_tolerance = s->GetDouble("rate_tolerance", c.rate_tolerance, 0.01, 0.99);
    c.rate_grace_s = s->GetDouble("rate_grace_s", c.rate_grace_s, 0, 600);
    c.auto_arm = s->GetBool("auto_arm", c.auto_arm);
    c.arm_to_run_s = s->GetDouble("arm_to_run_s", c.arm_to_run_s, 0, 60);
    c.rearm_after_fault = s->GetBool("rearm_after_fault", c.rearm_after_fault);
    c.stop_timeout_s = s->GetDouble("stop_timeout_s", c.stop_timeout_s, 0.1, 120);
    c.evict_after_s = s->GetDouble("evict_after_s", c.evict_after_s, 0.05, 600);
    c.settle_s = s->GetDouble("settle_s", c.settle_s, 0, 10);
    if (auto bb = s->Optional("black_box")) c.black_box = ParseBlackBox(*bb, c.rate_hz, d.variables);
    if (auto rt = s->Optional("rt")) {
      c.rt = ParseRt(*rt, strict, d.variables);
    } else {
      c.rt.strict = strict;
    }
    s->CheckNoUnknownKeys();
  }
  if (strict && d.supervisor.rearm_after_fault) {
    root.Required("supervisor").Required("rearm_after_fault").Fail(
        "value \"true\" is not allowed in a production deployment", "false (re-arming after a fault is an operator "
                                                                   "action on the robot)");
  }
  auto procs = root.Required("processes");
  std::set<std::string> names;
  int masters = 0;
  for (const auto& item : procs.Items()) {
    ProcessConfig p = ParseProcess(item, strict, d.variables);
    if (!names.insert(p.name).second)
      item.Required("name").Fail("process name \"" + p.name + "\" is used twice", "unique process names");
    masters += p.clock_master ? 1 : 0;
    d.processes.push_back(std::move(p));
  }
  if (d.processes.size() > 15)
    procs.Fail("list has " + std::to_string(d.processes.size()) + " processes", "at most 15 processes");
  if (masters > 1) procs.Fail("more than one process has clock_master: true", "at most one lockstep clock master");
  root.CheckNoUnknownKeys();
  return d;
}

}  // namespace

DeploymentConfig LoadDeploymentConfig(const std::string& path, const VariableOverrides& overrides) {
  return Parse(ConfigNode::LoadFile(path), overrides);
}

DeploymentConfig ParseDeploymentConfig(const std::string& yaml_text, const std::string& pretend_path,
                                       const VariableOverrides& overrides) {
  return Parse(ConfigNode::LoadString(yaml_text, pretend_path), overrides);
}

void AddRecorderProcess(DeploymentConfig* d, const std::string& output_path) {
  for (const auto& p : d->processes)
    if (p.name == "record")
      throw config::ConfigError(d->source_path + ": --record: the deployment already has a process named 'record'");
  if (d->processes.size() >= 15)
    throw config::ConfigError(d->source_path + ": --record: the deployment has 15 processes, the most allowed");
  ProcessConfig r;
  r.name = "record";
  r.executable = "locomanip-record";
  r.args = {"-o", output_path, "-q"};
  if (!d->source_path.empty()) r.args.insert(r.args.end(), {"--config-file", d->source_path});
  // What `locomanip replay` needs to bring the same controllers up again: the clock, the stack, the variables.
  r.args.insert(r.args.end(), {"--metadata", std::string("clock=") + ToString(d->clock), "--metadata",
                               "stack=" + d->stack});
  for (const auto& [k, v] : d->variables) r.args.insert(r.args.end(), {"--metadata", "var." + k + "=" + v});
  r.rank = 7;
  r.critical = false;
  r.restart = RestartPolicy::kNever;
  if (d->clock == ClockKind::kLockstep) {
    r.rate_hz = 1000;
    for (const auto& p : d->processes)
      if (p.clock_master && p.rate_hz > 0) r.rate_hz = p.rate_hz;
  }
  r.rt.strict = d->mode == DeploymentMode::kProduction;
  d->processes.push_back(std::move(r));
}

const char* ToString(ClockKind k) { return k == ClockKind::kLockstep ? "lockstep" : "wall"; }
const char* ToString(RestartPolicy p) {
  return p == RestartPolicy::kNever ? "never" : p == RestartPolicy::kAlways ? "always" : "on-failure";
}

}  // namespace locomanip::daemon
