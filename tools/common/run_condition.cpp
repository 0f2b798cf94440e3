#include "tools/common/run_condition.hpp"

#include <filesystem>

#include "config/loader/config_node.hpp"
#include "tools/common/world_option.hpp"

namespace locomanip::tools {

namespace fs = std::filesystem;

RunCondition ResolveRunCondition(const ConditionOptions& options, const std::string& config_path,
                                 const std::string& out_dir) {
  RunCondition c;
  c.variables = options.variables;
  c.world_set = options.world_set;
  if (!options.preset.empty()) {
    // LoadPreset's own messages name the option ("--preset NAME: … does not exist") or the file and key.
    c.preset = LoadPreset(options.preset, config_path);
    ApplyPresetDefaults(c.preset, &c.variables, &c.world_set);
  }
  if (!options.world.empty()) {
    try {
      c.world_file = ResolveWorld(options.world, config_path, &c.world);
    } catch (const config::ConfigError& e) {
      throw config::ConfigError("--world " + options.world + ": " + e.what());
    }
  }
  if (c.world_set.empty()) return c;
  try {
    std::string base = c.world_file;
    if (base.empty()) {
      if (!options.deployment_world)
        throw config::ConfigError("no --world to change (give --world ideal|realistic|FILE)");
      base = options.deployment_world();
    }
    // Every run of the condition is in the derived world; its name (realistic+compute.mode=none) is the
    // result's world, so a campaign folder of one variation refuses the results of another.
    fs::create_directories(out_dir);
    c.world_file = DeriveWorld(base, c.world_set, fs::canonical(out_dir).string() + "/world.yaml", &c.world);
    c.world_derived = true;
  } catch (const config::ConfigError& e) {
    throw config::ConfigError(std::string("--world-set: ") + e.what());
  } catch (const fs::filesystem_error& e) {
    throw config::ConfigError(std::string("--world-set: ") + e.what());
  }
  return c;
}

std::string RefuseCampaignVariable(const std::string& var, const OwnVariables& own,
                                   const std::map<std::string, std::string>* declared,
                                   const std::string& config_path) {
  const auto eq = var.find('=');
  const std::string name = var.substr(0, eq);
  if (eq == std::string::npos || name.empty()) return "--var " + var + ": expected NAME=VALUE";
  if (own.names.count(name)) return "--var " + var + ": set by " + own.program + " itself (" + own.hint + ")";
  if (declared && !declared->count(name))
    return "--var " + var + ": the deployment " + config_path + " declares no such variable";
  return "";
}

}  // namespace locomanip::tools
