#include "tools/common/preset.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <vector>

#include "config/loader/config_node.hpp"

namespace locomanip::tools {

namespace {

// A scalar's text as written (1.56 stays "1.56"; a sequence is re-emitted in flow style: [4, 4, 4, 0.5]).
std::string ValueText(const config::ConfigNode& n) {
  if (n.yaml().IsScalar()) return n.yaml().Scalar();
  if (!n.IsSequence()) n.Fail("is a mapping", "a scalar or a sequence of scalars");
  YAML::Emitter out;
  out << YAML::Flow << n.yaml();
  return out.c_str();
}

}  // namespace

Preset LoadPreset(const std::string& name_or_path, const std::string& config_path) {
  namespace fs = std::filesystem;
  fs::path path = name_or_path;
  if (name_or_path.find('/') == std::string::npos && path.extension() != ".yaml")
    path = fs::absolute(config_path).parent_path() / "presets" / (name_or_path + ".yaml");
  if (!fs::exists(path)) {
    const fs::path dir = fs::absolute(config_path).parent_path() / "presets";
    std::vector<std::string> names;  // sorted: the directory's order is the file system's
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
    std::sort(names.begin(), names.end());
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    throw config::ConfigError("--preset " + name_or_path + ": " + path.string() +
                              " does not exist; expected a preset name (" +
                              (known.empty() ? "none found" : known) + ") or a file");
  }
  const config::ConfigNode root = config::ConfigNode::LoadFile(fs::absolute(path).string());
  Preset p;
  p.source = fs::absolute(path).string();
  p.name = root.Required("name").AsString();
  p.description = root.GetString("description", "");
  if (auto vars = root.Optional("variables")) {
    if (!vars->IsMap()) vars->Fail("is not a mapping", "a mapping of deployment variable names to values");
    for (const std::string& k : vars->Keys()) p.variables.emplace_back(k, ValueText(vars->Required(k)));
  }
  if (auto world = root.Optional("world_set")) {
    if (!world->IsMap())
      world->Fail("is not a mapping", "a mapping of world key paths (compute.cpu_scale) to values");
    for (const std::string& k : world->Keys()) p.world_set.push_back(k + "=" + ValueText(world->Required(k)));
  }
  root.Allow({"source"});
  root.CheckNoUnknownKeys();
  return p;
}

void ApplyPresetDefaults(const Preset& preset, std::vector<std::string>* vars,
                         std::vector<std::string>* world_set) {
  const std::vector<std::string> explicit_vars = *vars;
  for (const auto& [name, value] : preset.variables) {
    const std::string prefix = name + "=";
    const bool given = std::any_of(explicit_vars.begin(), explicit_vars.end(), [&](const std::string& v) {
      return v.compare(0, prefix.size(), prefix) == 0;
    });
    if (!given) vars->push_back(prefix + value);
  }
  world_set->insert(world_set->begin(), preset.world_set.begin(), preset.world_set.end());
}

}  // namespace locomanip::tools
