// Simulator scenarios: what the world looks like and what happens in it (terrain, friction, payload, pushes,
// a cart, manipulation objects, the initial pose, the default run length). Loaded from YAML with
// config::ConfigNode, so every error names the file, line, key path, the offending value and the expectation,
// and unknown keys are errors:
//   config/scenarios/bad.yaml:3: terrain: value "mountains" is not one of the choices; expected one of flat |
//   blocks
// The schema with every key is in tools/sim/README.md ("Scenario files").
//
// RT class: setup only (allocates). Errors: config::ConfigError.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace locomanip::sim {

enum class TerrainKind : uint8_t { kFlat, kBlocks };
enum class BlockLayout : uint8_t {
  kAcross,  // long side along y: ridges the robot steps over while walking along +x (the default)
  kAlong,   // long side along x: strips under one side of the robot, a rolling disturbance
};
enum class BaseMode : uint8_t { kFloating, kFixed };
enum class PushPoint : uint8_t { kTrunk, kEndEffector };
enum class InitialPose : uint8_t { kStanding, kLying };

// The paper's random block terrain (Sambhus et al., Sec. IV): 20 blocks of height 1–3 cm, width 10–20 cm and
// length 1–7 m, each dimension drawn uniformly, block centres uniform over the region.
struct BlockTerrainSpec {
  int count = 20;
  std::array<double, 2> height_m = {0.01, 0.03};
  std::array<double, 2> width_m = {0.10, 0.20};
  std::array<double, 2> length_m = {1.0, 7.0};
  std::array<double, 2> region_x_m = {0.5, 10.5};  // block centres along the walking direction
  std::array<double, 2> region_y_m = {-0.5, 0.5};  // block centres across it
  BlockLayout layout = BlockLayout::kAcross;
  double max_yaw_rad = 0.0;  // each block turned by U(-max, max) about z
};

struct PayloadSpec {
  double mass_kg = 1.0;
  std::array<double, 3> offset_m = {0, 0, 0};  // from the end-effector site, in that site's frame
  double size_m = 0.04;                        // half edge of the (visual and collision) cube
};

struct PushSpec {
  std::array<double, 3> force_n = {0, 0, 0};  // world frame
  PushPoint point = PushPoint::kTrunk;  // trunk: at the trunk CoM; end_effector: at the end-effector site
  double start_s = 0;
  double duration_s = 0;
};

struct CartSpec {
  double mass_kg = 5.0;                                    // cart body
  double payload_kg = 0.0;                                 // load on the cart
  std::array<double, 3> half_size_m = {0.25, 0.18, 0.08};  // cart box
  double wheel_radius_m = 0.04;
  double wheel_friction = 0.02;  // sliding friction of the four wheel spheres: a free-rolling cart
  double distance_m = 0.75;      // cart centre ahead of the trunk origin, along the trunk's x
  bool attached = true;          // the gripper holds the handle (a connect equality) from t = 0
};

// Manipulation objects (`objects:` list; tools/sim/README.md "Scenario objects"). Positions are world [x, y]
// (z is where the object rests), yaw about z. Each name is a MuJoCo body name and the prefix of its summary
// keys.
struct BoxSpec {  // a free box, graspable at the centre of its top face (a weld while held)
  std::string name = "box";
  std::array<double, 3> half_size_m = {0.04, 0.04, 0.04};
  double mass_kg = 0.4;
  std::array<double, 3> position_m = {0.5, 0, 0};  // centre of the bottom face (z = what it stands on)
  double yaw_rad = 0;
  double friction = 0.8;
};
struct CupSpec {  // a free cylinder, graspable at the centre of its top; optionally standing in a drawer
  std::string name = "cup";
  double radius_m = 0.03;
  double height_m = 0.09;
  double mass_kg = 0.2;
  std::string in_drawer;                         // empty: position_m is in the world
  std::array<double, 3> position_m = {0, 0, 0};  // bottom centre; in_drawer: [x, y] from the drawer's centre
  double friction = 0.8;
};
struct TableSpec {  // static: a solid block from the floor to height_m (also a low stand)
  std::string name = "table";
  std::array<double, 2> half_size_m = {0.25, 0.35};  // top, [x, y]
  double height_m = 0.25;
  std::array<double, 2> position_m = {1.5, 0};  // top centre [x, y]
  double yaw_rad = 0;
  double friction = 0.8;
};
enum class DoorSide : uint8_t { kLeft, kRight };  // hinge on the approaching robot's left (+y) or right
enum class DoorOpens : uint8_t { kPush, kPull };  // away from the approaching robot (+x) or towards it
struct DoorSpec {  // a hinged leaf in a static frame, the frame plane across the approach direction (+x)
  std::string name = "door";
  std::array<double, 2> position_m = {1.0, 0};  // centre of the doorway [x, y]
  double yaw_rad = 0;                           // approach direction: +x turned by yaw
  double width_m = 0.8;                         // leaf width (hinge axis to free edge)
  double height_m = 1.2;
  double thickness_m = 0.03;
  double mass_kg = 4.0;
  DoorSide hinge_side = DoorSide::kLeft;
  DoorOpens opens = DoorOpens::kPush;
  double hinge_damping = 0.5;      // N·m·s/rad
  double hinge_friction_nm = 0.2;  // dry friction of the hinge once unlatched
  // The latch, a spring catch: while the leaf is within latch_travel_rad of closed the hinge friction is
  // latch_torque_nm, so the door stays shut until the opening torque exceeds it (a force of latch_torque_nm /
  // handle radius at the handle); beyond that angle the bolt is out of the strike.
  double latch_torque_nm = 3.0;
  double latch_travel_rad = 0.05;
  double max_angle_rad = 1.9;  // the door stop; 0 is the other stop (closed)
  double handle_height_m = 0.4;
  double handle_inset_m = 0.08;  // handle from the free edge
};
struct DrawerSpec {  // a drawer on a slide in a static cabinet whose front faces the approaching robot
  std::string name = "drawer";
  std::array<double, 2> position_m = {1.0, 0};  // centre of the cabinet's front face [x, y]
  double yaw_rad = 0;
  std::array<double, 3> cabinet_size_m = {0.4, 0.5, 0.36};  // depth (x), width (y), height (z)
  std::array<double, 2> cavity_z_m = {0.12, 0.32};  // the drawer's opening in the front face, [bottom, top]
  double mass_kg = 1.5;
  double slide_friction_n = 2.0;  // dry friction of the slide
  double slide_damping = 5.0;     // N·s/m
  double travel_m = 0.3;          // how far it pulls out
  double handle_height_m = 0.26;
};
struct ObjectsSpec {
  std::vector<BoxSpec> boxes;
  std::vector<CupSpec> cups;
  std::vector<TableSpec> tables;
  std::vector<DoorSpec> doors;
  std::vector<DrawerSpec> drawers;
  double capture_distance_m =
      0.05;  // grasp: gripper closed with the end effector this close to a grasp point
  bool empty() const {
    return boxes.empty() && cups.empty() && tables.empty() && doors.empty() && drawers.empty();
  }
};

struct InitialSpec {
  InitialPose pose = InitialPose::kStanding;
  // Base position; z absent = computed so that the lowest foot touches the ground.
  std::array<double, 2> base_xy_m = {0, 0};
  std::optional<double> base_z_m;
  std::array<double, 3> base_rpy_rad = {0, 0, 0};
  std::optional<std::array<double, 12>> leg_q;  // SDK order; absent = the pose's default
  std::optional<std::array<double, 4>> arm_q;   // absent = the description's carry configuration
};

struct Scenario {
  std::string source;  // file the scenario came from ("" = built-in default)
  std::string name = "default";
  std::optional<double> duration_s;  // default run length (the --duration option wins)
  std::optional<uint64_t> seed;      // default seed (the --seed option wins)
  BaseMode base = BaseMode::kFloating;
  TerrainKind terrain = TerrainKind::kFlat;
  BlockTerrainSpec blocks;
  double friction =
      0.8;  // ground, blocks and feet (the feet have contact priority, so their value is set too)
  std::optional<PayloadSpec> payload;
  std::vector<PushSpec> pushes;
  std::optional<CartSpec> cart;
  ObjectsSpec objects;
  InitialSpec initial;
};

// Reads and validates a scenario file. Throws config::ConfigError.
Scenario LoadScenario(const std::string& path);
// Same from text; `source_name` stands in for the file name in errors.
Scenario ParseScenario(const std::string& yaml_text, const std::string& source_name);

const char* ToString(TerrainKind kind) noexcept;

}  // namespace locomanip::sim
