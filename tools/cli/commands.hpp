// The built-in subcommands of the `locomanip` front command. Each takes the arguments after its name and
// returns the process exit code.
#pragma once

#include <string>
#include <vector>

#include "tools/common/install_paths.hpp"  // SelfDirectory, FindDefaultConfig

namespace locomanip::tools {

int HealthCommand(std::vector<std::string> args);
int OperatorCommand(const std::string& verb, std::vector<std::string> args);  // arm, disarm, damp, clear
int RunCommand(std::vector<std::string> args);
int CheckCommand(std::vector<std::string> args);  // preflight: tools/check/README.md

}  // namespace locomanip::tools
