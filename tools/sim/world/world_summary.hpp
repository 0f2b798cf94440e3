// The "world" object of sim_summary.json: which world produced a result — preset name, source file, every
// parameter of the sensor, actuator and terrain models (the compute section belongs to the processes that
// model it) and what was drawn for this episode (frictions) or applied (arm armature), plus the links'
// counters.
//
// RT class: exit-time code (allocates).
#pragma once

#include <array>
#include <optional>
#include <string>

#include "config/world/world_spec.hpp"
#include "record/json.hpp"
#include "tools/sim/world/friction_draw.hpp"
#include "tools/sim/world/link_model.hpp"

namespace locomanip::sim::world {

struct WorldOutcome {
  const FrictionDraw* frictions = nullptr;  // null: the scenario's one friction
  double scenario_friction = 0.0;
  std::array<double, 4> arm_armature{};         // as applied in the MuJoCo model
  const LinkCounters* lowstate_link = nullptr;  // null: no link model
  const LinkCounters* arm_link = nullptr;
  uint64_t leg_command_delay_overflows = 0;
};

// The JSON object of the summary's "world" key.
record::Json WorldJson(const config::WorldSpec& spec, const WorldOutcome& outcome);

}  // namespace locomanip::sim::world
