// `--preset NAME|FILE` of `locomanip run` and `locomanip bench terrain`: a named set of deployment variables
// and world keys that together make one experimental condition, e.g. `paper` (config/presets/paper.yaml: both
// NMPCs on Ipopt capped at the paper's 10 iterations, the 18-DoF locomotion WBC, the compute latency restated
// for the paper's machine). A preset only supplies defaults: an explicit --var or --world-set wins.
//
// RT class: setup only.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace locomanip::tools {

struct Preset {
  std::string name;                                            // the file's `name`
  std::string description;                                     // one line
  std::string source;                                          // the file it came from (absolute)
  std::vector<std::pair<std::string, std::string>> variables;  // deployment variables, in file order
  std::vector<std::string> world_set;  // "KEY.PATH=VALUE" (tools/common/world_option.hpp)
};

// `name_or_path`: a file, or the name of <dir of config_path>/presets/<name>.yaml. Throws config::ConfigError
// naming file, key path and expectation (unknown keys included).
Preset LoadPreset(const std::string& name_or_path, const std::string& config_path);

// Puts the preset's variables as NAME=VALUE into `vars` under the explicit ones (an entry of `vars` with the
// same NAME wins), and its world keys in front of `world_set` (so an explicit --world-set of the same key,
// applied later, wins). What every program with --preset does with it.
void ApplyPresetDefaults(const Preset& preset, std::vector<std::string>* vars,
                         std::vector<std::string>* world_set);

}  // namespace locomanip::tools
