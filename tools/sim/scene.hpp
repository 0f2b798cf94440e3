// The simulator's MuJoCo document: the robot generated from the description (model/mjcf.hpp sections), plus what
// the scenario adds — ground with the scenario friction, block terrain, a payload rigidly attached at the end
// effector, a wheeled cart held by the gripper, manipulation objects (objects.hpp), a weld that fixes the base — and
// the initial state.
//
// Scene conventions (all relied on by physics.cpp):
//   - terrain blocks and the ground are geoms of the world body (body 0): "ground contact" means a contact with a
//     geom of body 0. The cart is a free body, not ground.
//   - the trunk body's XML pose IS the initial base pose, so qpos0 holds it (a fixed base welds the trunk to the
//     world at qpos0 with MuJoCo's default relpose).
//   - the payload is a child body "payload" of the end-effector site's body; the cart is body "cart" with a
//     visual-only handle whose tip is where the end effector is at t = 0; the grip is the connect equality "grip".
//   - manipulation objects hang off static bodies or are free bodies, never geoms of body 0 (so touching a table
//     is not ground contact); their grips are the inactive equalities "<name>_grip" (objects.hpp).
//
// RT class: setup only.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <string>
#include <vector>

#include "locomanip/model/description.hpp"
#include "tools/sim/scenario.hpp"
#include "tools/sim/terrain.hpp"

namespace locomanip::sim {

// The configuration the simulation starts in, resolved from the scenario and the description.
struct InitialState {
  std::array<double, 3> base_pos{};
  std::array<double, 4> base_quat{1, 0, 0, 0};  // w, x, y, z
  std::array<double, 12> leg_q{};               // SDK order
  std::array<double, 4> arm_q{};
  std::array<double, 3> ee_pos{};  // end-effector site, world, in this configuration
};

struct Scene {
  std::string xml;
  std::vector<Block> blocks;
  InitialState initial;
  std::array<double, 3> cart_handle_tip{};  // in the cart body frame (the grip's body-2 anchor)
};

// Compiles an MJCF document held in memory (through a MuJoCo VFS). The caller owns the model (mj_deleteModel).
// Throws std::runtime_error with MuJoCo's message, which names the element.
mjModel* CompileMjcf(const std::string& xml);

// Throws std::runtime_error (MuJoCo compile errors name the element) when the document does not compile.
Scene BuildScene(const model::RobotDescription& description, const Scenario& scenario, uint64_t seed);

}  // namespace locomanip::sim
