// World variations (`--world-set`, tools/common/world_option.hpp DeriveWorld) and presets (`--preset`,
// tools/common/preset.hpp) against the shipped config/worlds and config/presets.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "config/loader/config_node.hpp"
#include "tools/common/preset.hpp"
#include "tools/common/world_option.hpp"

namespace locomanip::tools {
namespace {

namespace fs = std::filesystem;
const std::string kConfig = std::string(LOCOMANIP_TEST_CONFIG_DIR) + "/sim.yaml";

struct TempFolder {
  std::string path = (fs::temp_directory_path() / ("world_preset_" + std::to_string(::getpid()))).string();
  TempFolder() { fs::create_directories(path); }
  ~TempFolder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

TEST(WorldSet, DerivesTheBaseWorldWithTheKeysChangedAndNamesEveryChange) {
  TempFolder dir;
  config::WorldSpec base, derived;
  const std::string base_file = ResolveWorld("realistic", kConfig, &base);
  ASSERT_TRUE(base.compute.enabled());
  const std::string out = DeriveWorld(
      base_file, {"compute.mode=none", "compute.cpu_scale=1.56", "actuators.arm.armature=[4, 4, 4, 1]"},
      dir.path + "/world.yaml", &derived);
  EXPECT_EQ(out, dir.path + "/world.yaml");
  EXPECT_EQ(derived.name,
            "realistic+compute.mode=none+compute.cpu_scale=1.56+actuators.arm.armature=[4, 4, 4, 1]");
  EXPECT_FALSE(derived.compute.enabled());
  EXPECT_DOUBLE_EQ(derived.compute.cpu_scale, 1.56);
  ASSERT_TRUE(derived.actuators.arm.armature);
  EXPECT_DOUBLE_EQ((*derived.actuators.arm.armature)[0], 4.0);
  EXPECT_DOUBLE_EQ((*derived.actuators.arm.armature)[3], 1.0);
  // Everything not named stays the base's.
  EXPECT_EQ(derived.terrain.friction_range, base.terrain.friction_range);
  EXPECT_EQ(derived.compute.decomposition_riccati.per_iteration_ms,
            base.compute.decomposition_riccati.per_iteration_ms);
  // The derived file loads on its own, as the stack's processes load it.
  EXPECT_EQ(config::LoadWorld(out).name, derived.name);
}

TEST(WorldSet, BadOverridesAreRefusedNamingTheKey) {
  TempFolder dir;
  config::WorldSpec base, derived;
  const std::string base_file = ResolveWorld("realistic", kConfig, &base);
  const auto error = [&](const std::string& o) {
    try {
      DeriveWorld(base_file, {o}, dir.path + "/w.yaml", &derived);
    } catch (const config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("compute.mod=none").find("compute.mod: unknown key"), std::string::npos)
      << error("compute.mod=none");
  EXPECT_NE(error("compute.cpu_scale=fast").find("compute.cpu_scale"), std::string::npos);
  EXPECT_NE(error("cpu_scale").find("expected KEY.PATH=VALUE"), std::string::npos);
  EXPECT_NE(error("compute..mode=none").find("expected KEY.PATH=VALUE"), std::string::npos);
  EXPECT_NE(error("name=other").find("expected KEY.PATH=VALUE"),
            std::string::npos);  // the name records changes
}

TEST(Preset, ThePaperPresetStatesThePapersConditions) {
  const Preset p = LoadPreset("paper", kConfig);
  EXPECT_EQ(p.name, "paper");
  EXPECT_FALSE(p.description.empty());
  const auto var = [&](const std::string& k) {
    for (const auto& [name, value] : p.variables)
      if (name == k) return value;
    return std::string("(absent)");
  };
  EXPECT_EQ(var("nmpc_solver"), "ipopt");
  EXPECT_EQ(var("nmpc_iterations"), "10");
  EXPECT_EQ(var("wbc_model"), "locomotion");
  ASSERT_EQ(p.world_set.size(), 1u);
  EXPECT_EQ(p.world_set[0], "compute.cpu_scale=1.56");
}

TEST(Preset, DefaultsGoUnderTheExplicitVariablesAndWorldKeys) {
  Preset p;
  p.variables = {{"nmpc_solver", "ipopt"}, {"nmpc_iterations", "10"}};
  p.world_set = {"compute.cpu_scale=1.56"};
  // nmpc_iterations_max is another variable: a prefix of a name is not the name.
  std::vector<std::string> vars = {"nmpc_iterations=60", "nmpc_iterations_max=3"};
  std::vector<std::string> world_set = {"compute.cpu_scale=2"};
  ApplyPresetDefaults(p, &vars, &world_set);
  EXPECT_EQ(vars,
            (std::vector<std::string>{"nmpc_iterations=60", "nmpc_iterations_max=3", "nmpc_solver=ipopt"}));
  // The preset's key first, so the explicit one (applied after it) wins.
  EXPECT_EQ(world_set, (std::vector<std::string>{"compute.cpu_scale=1.56", "compute.cpu_scale=2"}));
}

TEST(Preset, UnknownNamesAndKeysAreErrorsThatSayWhatExists) {
  TempFolder dir;
  try {
    LoadPreset("papr", kConfig);
    FAIL() << "no error";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("expected a preset name (paper"), std::string::npos) << e.what();
  }
  const std::string file = dir.path + "/bad.yaml";
  std::ofstream(file) << "name: bad\nvariables: {a: 1}\nworld: {compute.mode: none}\n";
  try {
    LoadPreset(file, kConfig);
    FAIL() << "no error";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("world"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace locomanip::tools
