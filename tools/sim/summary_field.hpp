// One member of sim_summary.json: its key and its value, built with the project's one JSON library
// (record/json.hpp). The simulator's parts (the run evaluation, the objects, the world, the simulation's own
// counters) each return their members in order; RunSummary::ToJson writes them.
#pragma once

#include <string>
#include <utility>

#include "record/json.hpp"

namespace locomanip::sim {

using SummaryField = std::pair<std::string, record::Json>;

}  // namespace locomanip::sim
