// Where the tools find their siblings and the default deployment: one definition for the `locomanip` front
// command and the benchmark drivers.
#pragma once

#include <string>

namespace locomanip::tools {

// Directory of the running executable (build/bin or /usr/bin): sibling programs are found there.
std::string SelfDirectory();

// The default deployment config/sim.yaml, the first that exists of: ./config/sim.yaml,
// <executable>/../../config (an in-tree build), the source tree this binary was built from (an out-of-tree
// build such as cmake -B /tmp/build), /etc/locomanip/sim.yaml (installed). Returns "config/sim.yaml" when
// none exists, so that the error that follows names the conventional path.
std::string FindDefaultConfig();

}  // namespace locomanip::tools
