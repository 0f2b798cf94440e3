// The condition of a run or a campaign (tools/common/run_condition.hpp) from --preset, --var, --world and
// --world-set, against the shipped config/worlds and config/presets: what wins over what, where the derived
// world goes, and errors that name the option and the value at fault.
#include "tools/common/run_condition.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "config/loader/config_node.hpp"

namespace locomanip::tools {
namespace {

namespace fs = std::filesystem;
const std::string kConfig = std::string(LOCOMANIP_TEST_CONFIG_DIR) + "/sim.yaml";

struct TempFolder {
  std::string path = (fs::temp_directory_path() / ("run_condition_" + std::to_string(::getpid()))).string();
  ~TempFolder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

// The message of the ConfigError ResolveRunCondition throws ("no error" if none).
std::string ErrorOf(const ConditionOptions& options, const std::string& out_dir) {
  try {
    ResolveRunCondition(options, kConfig, out_dir);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(RunCondition, NothingGivenIsTheDeploymentsOwnWorldAndNothingIsWritten) {
  TempFolder out;
  ConditionOptions o;
  o.variables = {"nmpc_iterations=30"};
  const RunCondition c = ResolveRunCondition(o, kConfig, out.path);
  EXPECT_EQ(c.variables, o.variables);
  EXPECT_TRUE(c.preset.name.empty());
  EXPECT_TRUE(c.world_file.empty());
  EXPECT_FALSE(c.world_derived);
  EXPECT_FALSE(fs::exists(out.path)) << "no key set: no folder made";
}

TEST(RunCondition, ANamedWorldResolvesNextToTheDeployment) {
  TempFolder out;
  ConditionOptions o;
  o.world = "ideal";
  const RunCondition c = ResolveRunCondition(o, kConfig, out.path);
  EXPECT_EQ(c.world_file,
            fs::absolute(std::string(LOCOMANIP_TEST_CONFIG_DIR) + "/worlds/ideal.yaml").string());
  EXPECT_EQ(c.world.name, "ideal");
  EXPECT_FALSE(c.world_derived);
  EXPECT_FALSE(fs::exists(out.path));
}

TEST(RunCondition, ThePresetGoesUnderTheExplicitOptionsAndTheWorldIsDerivedIntoTheOutputFolder) {
  TempFolder out;
  ConditionOptions o;
  o.world = "realistic";
  o.preset = "paper";
  o.variables = {"nmpc_iterations=60"};
  o.world_set = {"compute.mode=none"};
  const RunCondition c = ResolveRunCondition(o, kConfig, out.path + "/nested");
  EXPECT_EQ(c.preset.name, "paper");
  // The explicit iteration cap wins; the preset's other variables follow it.
  EXPECT_EQ(c.variables,
            (std::vector<std::string>{"nmpc_iterations=60", "nmpc_solver=ipopt", "wbc_model=locomotion"}));
  EXPECT_EQ(c.world_set, (std::vector<std::string>{"compute.cpu_scale=1.56", "compute.mode=none"}));
  EXPECT_TRUE(c.world_derived);
  EXPECT_EQ(c.world_file, fs::canonical(out.path + "/nested").string() + "/world.yaml");
  EXPECT_EQ(c.world.name, "realistic+compute.cpu_scale=1.56+compute.mode=none");
  EXPECT_FALSE(c.world.compute.enabled());
  EXPECT_EQ(config::LoadWorld(c.world_file).name, c.world.name);
}

TEST(RunCondition, WithoutAWorldTheKeysChangeTheDeploymentsWorld) {
  TempFolder out;
  ConditionOptions o;
  o.world_set = {"compute.cpu_scale=2"};
  o.deployment_world = [] { return std::string(LOCOMANIP_TEST_CONFIG_DIR) + "/worlds/realistic.yaml"; };
  const RunCondition c = ResolveRunCondition(o, kConfig, out.path);
  EXPECT_EQ(c.world.name, "realistic+compute.cpu_scale=2");
  // A program without a deployment world to fall back on says which option is missing.
  o.deployment_world = nullptr;
  EXPECT_EQ(ErrorOf(o, out.path).rfind("--world-set: no --world to change", 0), 0u) << ErrorOf(o, out.path);
}

TEST(RunCondition, ErrorsNameTheOptionAndTheValue) {
  TempFolder out;
  ConditionOptions world;
  world.world = "moon";
  EXPECT_EQ(ErrorOf(world, out.path).rfind("--world moon: ", 0), 0u) << ErrorOf(world, out.path);
  ConditionOptions preset;
  preset.preset = "papr";
  EXPECT_EQ(ErrorOf(preset, out.path).rfind("--preset papr: ", 0), 0u) << ErrorOf(preset, out.path);
  ConditionOptions key;
  key.world = "realistic";
  key.world_set = {"compute.mod=none"};
  const std::string e = ErrorOf(key, out.path);
  EXPECT_EQ(e.rfind("--world-set: ", 0), 0u) << e;
  EXPECT_NE(e.find("compute.mod: unknown key"), std::string::npos) << e;
}

TEST(RefuseCampaignVariable, AcceptsDeclaredVariablesAndRefusesTheProgramsOwnNamingThem) {
  const OwnVariables own{"bench terrain", {"seed", "dds_domain"}, "use its own option"};
  const std::map<std::string, std::string> declared{{"seed", "0"}, {"nmpc_iterations", "60"}};
  EXPECT_EQ(RefuseCampaignVariable("nmpc_iterations=30", own, &declared, "sim.yaml"), "");
  EXPECT_EQ(RefuseCampaignVariable("seed=3", own, &declared, "sim.yaml"),
            "--var seed=3: set by bench terrain itself (use its own option)");
  EXPECT_EQ(RefuseCampaignVariable("nope=3", own, &declared, "sim.yaml"),
            "--var nope=3: the deployment sim.yaml declares no such variable");
  EXPECT_EQ(RefuseCampaignVariable("nope", own, &declared, "sim.yaml"), "--var nope: expected NAME=VALUE");
  EXPECT_EQ(RefuseCampaignVariable("=3", own, &declared, "sim.yaml"), "--var =3: expected NAME=VALUE");
  // Without the deployment's list only the program's own are refused.
  EXPECT_EQ(RefuseCampaignVariable("nope=3", own, nullptr, "sim.yaml"), "");
}

}  // namespace
}  // namespace locomanip::tools
