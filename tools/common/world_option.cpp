#include "tools/common/world_option.hpp"

#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "config/loader/config_node.hpp"

namespace locomanip::tools {

std::string ResolveWorld(const std::string& name_or_path, const std::string& config_path,
                         config::WorldSpec* spec) {
  const std::filesystem::path dir = std::filesystem::absolute(config_path).parent_path();
  const std::string path = std::filesystem::absolute(config::WorldPath(name_or_path, dir.string())).string();
  *spec = config::LoadWorld(path);
  return path;
}

namespace {

// node[path[i]][path[i+1]]… = value; intermediate maps are created (a copied YAML::Node shares its target).
void SetPath(YAML::Node node, const std::vector<std::string>& path, std::size_t i, const YAML::Node& value) {
  if (i + 1 == path.size()) {
    node[path[i]] = value;
    return;
  }
  SetPath(node[path[i]], path, i + 1, value);
}

std::vector<std::string> SplitDots(const std::string& key) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = key.find('.', start);
    parts.push_back(key.substr(start, dot - start));
    if (dot == std::string::npos) return parts;
    start = dot + 1;
  }
}

}  // namespace

std::string DeriveWorld(const std::string& base_file, const std::vector<std::string>& overrides,
                        const std::string& out_path, config::WorldSpec* spec) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(base_file);
  } catch (const YAML::Exception& e) {
    throw config::ConfigError(base_file + ": " + e.what());
  }
  std::string name = root["name"] ? root["name"].as<std::string>() : std::string("world");
  for (const std::string& o : overrides) {
    const auto eq = o.find('=');
    const std::vector<std::string> path = SplitDots(eq == std::string::npos ? "" : o.substr(0, eq));
    bool bad = eq == std::string::npos || eq == 0 || eq + 1 == o.size();
    for (const auto& p : path) bad |= p.empty();
    if (bad || path[0] == "name")
      throw config::ConfigError(o + ": expected KEY.PATH=VALUE with a key of the world file " +
                                "(config/worlds/README.md), e.g. compute.cpu_scale=1.56");
    YAML::Node value;
    try {
      value = YAML::Load(o.substr(eq + 1));
    } catch (const YAML::Exception& e) {
      throw config::ConfigError(o + ": the value is not YAML: " + e.what());
    }
    SetPath(root, path, 0, value);
    name += "+" + o;
  }
  root["name"] = name;
  YAML::Emitter out;
  out << root;
  const std::string path = std::filesystem::absolute(out_path).string();
  std::ofstream file(path);
  // The base file's name only: the text enters the campaigns' fingerprints, which must not depend on where
  // the checkout or a snapshot of it lives (a folder run from one path resumes from another).
  file << "# Derived from " << std::filesystem::path(base_file).filename().string()
       << " by --world-set (tools/common/world_option.hpp); do not edit.\n"
       << out.c_str() << "\n";
  if (!file) throw config::ConfigError(path + ": cannot write the derived world");
  file.close();
  *spec = config::LoadWorld(path);
  return path;
}

namespace {
void WriteModel(const char* name, const config::LatencyModel& m, JsonWriter& j) {
  j.Key(name).BeginObject();
  j.Field("constant_ms", m.constant_ms);
  j.Field("per_iteration_ms", m.per_iteration_ms);
  j.EndObject();
}
}  // namespace

void WriteWorldSummary(const config::WorldSpec& spec, JsonWriter& j) {
  j.Field("world_preset", spec.name);
  j.Field("world_file", spec.source);
  const config::ComputeSpec& c = spec.compute;
  j.Key("compute").BeginObject();
  j.Field("mode", config::ToString(c.mode));
  j.Field("machine_class", c.machine_class);
  j.Field("cpu_scale", c.cpu_scale);
  j.Field("deadline_one_period", c.deadline_one_period);
  WriteModel("decomposition_riccati", c.decomposition_riccati, j);
  WriteModel("decomposition_ipopt", c.decomposition_ipopt, j);
  WriteModel("kinocentroidal_ipopt", c.kinocentroidal_ipopt, j);
  WriteModel("wbc", c.wbc, j);
  j.EndObject();
}

std::string DescribeWorld(const config::WorldSpec& spec) {
  char buf[512];
  const config::ComputeSpec& c = spec.compute;
  if (!c.enabled()) {
    std::snprintf(buf, sizeof buf, "world: %s (%s): compute free on the lockstep clock", spec.name.c_str(),
                  spec.source.c_str());
  } else {
    std::snprintf(buf, sizeof buf,
                  "world: %s (%s): compute latency %s, cpu_scale %.3g (%s); Riccati %.3g + %.3g ms/it, "
                  "Ipopt %.3g + %.3g ms/it, kino-centroidal %.3g + %.3g ms/it",
                  spec.name.c_str(), spec.source.c_str(), config::ToString(c.mode), c.cpu_scale,
                  c.machine_class.c_str(), c.decomposition_riccati.constant_ms,
                  c.decomposition_riccati.per_iteration_ms, c.decomposition_ipopt.constant_ms,
                  c.decomposition_ipopt.per_iteration_ms, c.kinocentroidal_ipopt.constant_ms,
                  c.kinocentroidal_ipopt.per_iteration_ms);
  }
  return buf;
}

}  // namespace locomanip::tools
