// `locomanip bench terrain compare A B`: the same episodes in two campaigns (a change off in A, on in B),
// paired per controller (campaign_comparison.hpp). Prints the table, or with --json the comparison JSON.
#pragma once

namespace locomanip::tools::bench {

// argv[0] is "compare". Exit status: 0 compared; 2 usage error, an unreadable folder, or two campaigns that
// are not of the same episodes.
int CompareCommand(int argc, char** argv);

}  // namespace locomanip::tools::bench
