// The experimental condition a run or a campaign runs in, from the options `locomanip run`, `bench terrain`
// and `bench robustness` share: `--preset` (tools/common/preset.hpp) supplies deployment variables and world
// keys as defaults under `--var` and `--world-set`, `--world` names the base world and `--world-set` derives
// a variation of it into OUT/world.yaml (tools/common/world_option.hpp). One resolution for the three
// programs, so a condition means the same in each and every result names the world that produced it.
//
// RT class: setup only.
#pragma once

#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "config/world/world_spec.hpp"
#include "tools/common/preset.hpp"

namespace locomanip::tools {

struct ConditionOptions {
  std::string world;                   // --world ideal|realistic|FILE; "" = the deployment's own
  std::vector<std::string> world_set;  // --world-set KEY.PATH=VALUE, in command-line order
  std::string preset;                  // --preset NAME|FILE; "" = none
  std::vector<std::string> variables;  // --var NAME=VALUE as given
  // The base world file when `world` is "" and keys are set (`locomanip run`: the deployment's `world`
  // variable); throws config::ConfigError when there is none. Unused when `world` is given.
  std::function<std::string()> deployment_world;
};

struct RunCondition {
  Preset preset;                       // name "" without --preset
  std::vector<std::string> variables;  // the explicit ones, then the preset's not given explicitly
  std::vector<std::string> world_set;  // the preset's keys, then the explicit ones (applied later: they win)
  std::string world_file;              // absolute; "" when neither --world nor a key was given
  bool world_derived = false;          // world_file is OUT/world.yaml, derived here
  config::WorldSpec world;             // the world of world_file (defaults when world_file is "")
};

// Loads the preset and puts it under the explicit options, resolves `--world` against the deployment's
// folder and, when keys are set, derives OUT/world.yaml (creating `out_dir` only then). Throws
// config::ConfigError whose message starts with the option and the value at fault: "--preset NAME: …",
// "--world NAME: …", "--world-set: KEY=VALUE: …".
RunCondition ResolveRunCondition(const ConditionOptions& options, const std::string& config_path,
                                 const std::string& out_dir);

// The variables a campaign program sets itself for each run stay its own: an override would make the
// campaign lie about them.
struct OwnVariables {
  std::string program;          // "bench terrain"
  std::set<std::string> names;  // seed, dds_domain, ...
  std::string hint;             // why, or what to use instead: "use its own option"
};
// "" when `var` (a --var argument) may go to every run of the campaign; else why not, starting with
// "--var VAR: ": not NAME=VALUE, one of `own`, or (when `declared` is given) not a variable the deployment
// `config_path` declares.
std::string RefuseCampaignVariable(const std::string& var, const OwnVariables& own,
                                   const std::map<std::string, std::string>* declared,
                                   const std::string& config_path);

}  // namespace locomanip::tools
