// Manipulation objects of a scenario (scenario.hpp `objects:`): their MJCF, the grasp, the door latch and the
// objects' part of the run summary.
//
// MJCF (ObjectsMjcf): boxes and cups are free bodies; a table is a static block; a door is a static frame
// (two posts and a lintel) with a leaf on a hinge; a drawer is a static cabinet with a drawer on a slide.
// Collision classes:
//   robot geoms      contype 1, conaffinity 0 (model/mjcf)     ground     1 / 1
//   boxes, cups      1 / 0: they touch the ground, tables, cabinets, drawers and doors, never the robot (a
//   held
//                    object inside the coarse fingers would fight the grasp)
//   tables           1 / 1: touch everything
//   frames, cabinets, door leaves, drawers   2 / 1: touch the robot, boxes and cups, not each other (a drawer
//                    rides on its slide joint, not on the cabinet; a leaf swings free of its frame)
// Furniture hangs off static bodies (not the world body), so the simulator's ground-contact and fall logic
// never counts it as ground.
//
// The grasp: real finger contact with the coarse Kinova finger capsules is fragile in MuJoCo, so a grasp is
// an equality constraint. When the finger servos' commanded angle crosses half of the finger range upwards
// (the gripper closing, as commanded over CAN) and the end-effector site is within capture_distance_m of an
// object's grasp point, that object's equality "<name>_grip" is activated at the current relative pose: a
// weld for boxes and cups (carried rigidly), a connect (a ball joint at the handle) for door and drawer
// handles, so the hand may turn while the leaf swings or the drawer slides. Opening the gripper (the target
// falling below half) releases it. MuJoCo 2.2.2 keeps eq_active in mjModel; it is read when the constraints
// are built in mj_step1, so switching it (and rewriting eq_data with the relative pose) between steps takes
// effect from the next step.
//
// The latch: a spring catch. While the leaf is within latch_travel_rad of closed its hinge's dry friction
// (dof_frictionloss, also read per step) is latch_torque_nm; beyond it the bolt is out of the strike and only
// hinge_friction_nm remains. So the door holds against any opening torque below latch_torque_nm (a pull of
// latch_torque_nm / r at a handle r from the hinge) and opens above it; closing it again re-engages the
// catch.
//
// RT class: ObjectsMjcf and the Objects constructor are setup; Step is noexcept and allocation-free;
// SummaryFields is exit-time code.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "tools/sim/scenario.hpp"
#include "tools/sim/summary_field.hpp"

namespace locomanip::sim {

// World-body XML of every object and the equality elements of their grips ("<name>_grip", inactive at start).
// `hand_body` is the body of the end-effector site, `ee_in_hand` the site's position in it (the connect
// anchor).
struct ObjectsXml {
  std::string worldbody;
  std::string equality;
};
ObjectsXml ObjectsMjcf(const ObjectsSpec& spec, const std::string& hand_body,
                       const Eigen::Vector3d& ee_in_hand);

class Objects {
 public:
  // Resolves the objects' bodies, joints, sites and equalities in the compiled scene. Throws
  // std::runtime_error when one is missing.
  Objects(const mjModel* m, const ObjectsSpec& spec, int trunk_body, int hand_body, int ee_site);

  // Once per physics step on a prepared state (kinematics of x(t)): the grasp from the gripper command
  // (`gripper_closing_fraction`: the finger servos' mean target over the finger range, 0 open … 1 closed),
  // the latch, and the statistics. Writes eq_active / eq_data / dof_frictionloss of `m`; effective from the
  // next mj_step1.
  void Step(mjModel* m, const mjData* d, double gripper_fraction) noexcept;

  bool empty() const noexcept { return items_.empty(); }
  uint64_t grasps() const noexcept { return grasps_; }
  uint64_t releases() const noexcept { return releases_; }
  uint64_t grasp_misses() const noexcept { return misses_; }
  int held() const noexcept { return held_; }  // index into the graspable items, -1 none
  const char* held_name() const noexcept;
  // Door angle (rad, positive opening) / drawer opening (m) of the named object; NaN if there is none.
  double JointValue(const mjData* d, const std::string& name) const;
  bool latched(const std::string& door) const;

  // Summary keys (tools/sim/README.md "Scenario objects"): (name, JSON value text).
  std::vector<SummaryField> SummaryFields(const mjData* d) const;

 private:
  enum class Kind : uint8_t { kBox, kCup, kTable, kDoor, kDrawer };
  struct Item {
    Kind kind;
    std::string name;
    int body = -1;            // the moving body (box, cup, leaf, drawer); tables: their static body
    int grasp_site = -1;      // -1: not graspable (tables)
    int eq = -1;              // the grip equality
    int qpos = -1, dof = -1;  // hinge / slide
    // Door: latch; doorway frame for the pass-through measure.
    double latch_torque = 0, hinge_friction = 0, latch_travel = 0, half_width = 0;
    Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // doorway centre / cabinet front, world [x, y]
    double yaw = 0;
    // Tables: top footprint and height; boxes and cups: centre height above their bottom.
    Eigen::Vector2d half_size = Eigen::Vector2d::Zero();
    double height = 0;
    // Statistics.
    double value_max = 0;          // door angle / drawer opening
    double past_frame_max = -1e9;  // door: the trunk's distance past the door plane while inside the doorway
    bool released = false;         // door: the latch ever let go
    uint64_t grasps = 0;
  };
  std::vector<Item> items_;
  double capture_distance_ = 0.05;
  int hand_body_ = -1, ee_site_ = -1, trunk_body_ = -1;
  bool closed_ = false;  // the gripper command's state at the last step
  int held_ = -1;        // index into items_
  uint64_t grasps_ = 0, releases_ = 0, misses_ = 0;
  // End effector to the nearest grasp point when the gripper last closed (diagnosis of a miss); NaN before.
  double last_attempt_distance_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace locomanip::sim
