// `--world ideal|realistic|FILE` of `locomanip run` and `locomanip bench terrain`: which world the run is in
// (config/world/world_spec.hpp), resolved against the deployment's folder, validated before anything starts,
// and written into the run summary so a result always names the world that produced it.
//
// RT class: setup only.
#pragma once

#include <string>
#include <vector>

#include "config/world/world_spec.hpp"
#include "tools/common/json_writer.hpp"

namespace locomanip::tools {

// The world file of `name_or_path` next to the deployment `config_path` (ideal, realistic →
// <dir>/worlds/*.yaml), made absolute. Throws config::ConfigError when it does not load.
std::string ResolveWorld(const std::string& name_or_path, const std::string& config_path,
                         config::WorldSpec* spec);
// `--world-set KEY.PATH=VALUE ...` (locomanip run, bench terrain): the world file `base_file` with those keys
// replaced (VALUE is YAML: 1.56, none, [4, 4, 4, 0.5]), written to `out_path` under the name
// "<base name>+KEY.PATH=VALUE+…", so that every result names the variation that produced it. The result is
// loaded like any world (an unknown key or a bad value is a ConfigError naming the key path); a malformed
// override (no '=', empty key) is a ConfigError naming it. Returns `out_path`, absolute.
std::string DeriveWorld(const std::string& base_file, const std::vector<std::string>& overrides,
                        const std::string& out_path, config::WorldSpec* spec);

// "world_preset", "world_file" and a "compute" object with every parameter of the compute-latency model.
void WriteWorldSummary(const config::WorldSpec& spec, JsonWriter& j);
// One line for the console: the preset, its file and what the compute model does.
std::string DescribeWorld(const config::WorldSpec& spec);

}  // namespace locomanip::tools
