// Claims about the scenario objects (tools/sim/objects.hpp): `objects:` errors name the key path, value and
// expectation; the compiled scene contains every object's bodies, joints, sites and grip equalities; a grasp
// happens only with the gripper closing while the end effector is within the capture distance, holds the
// object at the hand, and lets go when the gripper opens; the door latch holds below its torque and opens
// above it.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <string>

#include "alloc_guard.hpp"
#include "config/loader/config_node.hpp"
#include "locomanip/model/description.hpp"
#include "sim_test_support.hpp"
#include "tools/sim/physics.hpp"

namespace locomanip::sim {
namespace {

const model::RobotDescription& Description() {
  static const model::RobotDescription d = model::LoadRobotDescription(model::DefaultRobotDescriptionPath());
  return d;
}

std::string ErrorOf(const std::string& yaml) {
  try {
    ParseScenario(yaml, "bad.yaml");
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(SimObjects, ShippedObjectScenariosLoad) {
  for (const char* name : {"pick_and_place.yaml", "door.yaml", "drawer.yaml"}) {
    SCOPED_TRACE(name);
    const Scenario s = LoadScenario(test::ScenarioPath(name));
    EXPECT_FALSE(s.objects.empty());
  }
  const Scenario pp = LoadScenario(test::ScenarioPath("pick_and_place.yaml"));
  ASSERT_EQ(pp.objects.boxes.size(), 1u);
  EXPECT_GE(pp.objects.boxes[0].mass_kg, 0.3);
  EXPECT_LE(pp.objects.boxes[0].mass_kg, 0.5);
  EXPECT_EQ(LoadScenario(test::ScenarioPath("door.yaml")).objects.doors.size(), 1u);
  EXPECT_EQ(LoadScenario(test::ScenarioPath("drawer.yaml")).objects.cups.size(), 1u);
}

TEST(SimObjects, ObjectErrorsNameTheKeyPathValueAndExpectation) {
  const std::string type = ErrorOf("objects:\n  - {type: sofa}\n");
  EXPECT_NE(type.find("bad.yaml:2"), std::string::npos) << type;
  EXPECT_NE(type.find("objects[0].type"), std::string::npos) << type;
  EXPECT_NE(type.find("\"sofa\""), std::string::npos) << type;
  EXPECT_NE(type.find("box | cup | table | door | drawer"), std::string::npos) << type;
  const std::string mass = ErrorOf("objects:\n  - {type: box, mass_kg: 0}\n");
  EXPECT_NE(mass.find("objects[0].mass_kg"), std::string::npos) << mass;
  const std::string unknown = ErrorOf("objects:\n  - {type: door, latch_nm: 3}\n");
  EXPECT_NE(unknown.find("objects[0].latch_nm: unknown key"), std::string::npos) << unknown;
  const std::string twice = ErrorOf("objects:\n  - {type: box}\n  - {type: box}\n");
  EXPECT_NE(twice.find("objects[1].type"), std::string::npos) << twice;
  EXPECT_NE(twice.find("a second object named \"box\""), std::string::npos) << twice;
  const std::string handle = ErrorOf("objects:\n  - {type: door, height_m: 1.0, handle_height_m: 1.2}\n");
  EXPECT_NE(handle.find("objects[0].handle_height_m"), std::string::npos) << handle;
  const std::string cup = ErrorOf("objects:\n  - {type: cup, in_drawer: kitchen}\n");
  EXPECT_NE(cup.find("objects[0].in_drawer"), std::string::npos) << cup;
  EXPECT_NE(cup.find("no drawer named \"kitchen\""), std::string::npos) << cup;
  const std::string hinge = ErrorOf("objects:\n  - {type: door, hinge_side: top}\n");
  EXPECT_NE(hinge.find("objects[0].hinge_side"), std::string::npos) << hinge;
  EXPECT_NE(ErrorOf("grasp_capture_distance_m: 2\n").find("grasp_capture_distance_m"), std::string::npos);
}

Scenario AllObjects() {
  return ParseScenario(
      "base: fixed\n"
      "objects:\n"
      "  - {type: table, height_m: 0.25, position_m: [2, 0]}\n"
      "  - {type: box, position_m: [2, 0, 0.25]}\n"
      "  - {type: door, position_m: [4, 0], latch_torque_nm: 3}\n"
      "  - {type: drawer, position_m: [4, 2]}\n"
      "  - {type: cup, in_drawer: drawer}\n",
      "objects.yaml");
}

TEST(SimObjects, CompiledSceneHoldsEveryObjectWithInactiveGrips) {
  const Scenario s = AllObjects();
  Physics p(Description(), s, 0, 0.001);
  const mjModel* m = p.model();
  for (const char* body : {"table", "box", "door_frame", "door", "drawer_cabinet", "drawer", "cup"})
    EXPECT_GE(mj_name2id(m, mjOBJ_BODY, body), 0) << body;
  EXPECT_EQ(m->jnt_type[mj_name2id(m, mjOBJ_JOINT, "door_hinge")], mjJNT_HINGE);
  EXPECT_EQ(m->jnt_type[mj_name2id(m, mjOBJ_JOINT, "drawer_slide")], mjJNT_SLIDE);
  EXPECT_EQ(m->jnt_type[mj_name2id(m, mjOBJ_JOINT, "box_free")], mjJNT_FREE);
  for (const char* site : {"box_grasp", "cup_grasp", "door_handle", "drawer_handle"})
    EXPECT_GE(mj_name2id(m, mjOBJ_SITE, site), 0) << site;
  for (const char* eq : {"box_grip", "cup_grip", "door_grip", "drawer_grip"}) {
    const int e = mj_name2id(m, mjOBJ_EQUALITY, eq);
    ASSERT_GE(e, 0) << eq;
    EXPECT_EQ(m->eq_active[e], 0) << eq;
  }
  EXPECT_EQ(m->eq_type[mj_name2id(m, mjOBJ_EQUALITY, "box_grip")], mjEQ_WELD);
  EXPECT_EQ(m->eq_type[mj_name2id(m, mjOBJ_EQUALITY, "door_grip")], mjEQ_CONNECT);
  EXPECT_NE(p.scene().xml.find("<body name=\"drawer\""), std::string::npos);
  // Furniture is not ground: the table is a static body of its own.
  EXPECT_NE(m->geom_bodyid[mj_name2id(m, mjOBJ_GEOM, "table")], 0);
  // Nothing falls through anything: after 0.5 s the box stands on the table and the cup in the drawer.
  for (int k = 0; k < 500; ++k) {
    p.Prepare();
    p.StepObjects();
    p.Advance();
  }
  p.Prepare();
  const auto fields = p.objects()->SummaryFields(p.data());
  auto value = [&](const std::string& key) {
    for (const auto& [k, v] : fields)
      if (k == key) return record::DumpJson(v);  // the text the file holds
    return std::string("missing");
  };
  EXPECT_EQ(value("box_on_table"), "true");
  EXPECT_NEAR(std::stod(value("box_final_height_m")), 0.25 + 0.04, 0.005);
  EXPECT_NEAR(std::stod(value("cup_final_height_m")), 0.12 + 0.0135 + 0.045, 0.005);
  EXPECT_EQ(value("drawer_opening_max_m"), "0");
  EXPECT_EQ(value("door_latch_released"), "false");
  EXPECT_EQ(value("grasps"), "0");
}

// The hung robot holds its arm with a joint PD through the arm actuators (as the Kinova torque loop would); a
// box stands on a stand right under the end effector, its grasp point `gap_m` below it.
struct GraspRig {
  explicit GraspRig(double gap_m) : scenario(Rig(gap_m)), p(Description(), scenario, 0, 0.001) {
    p.Prepare();
    for (int j = 0; j < kArm; ++j) q0[j] = p.arm_q(j);
  }
  static Scenario Rig(double gap_m) {
    // Hung robot (fixed base, feet in the air); the end effector of the carry pose is found first, then a box
    // is put on a stand so that its grasp point (top centre) is `gap_m` below the end effector.
    Scenario probe;
    probe.base = BaseMode::kFixed;
    probe.initial.base_z_m = 0.5;
    const Scene scene = BuildScene(Description(), probe, 0);
    const auto& ee = scene.initial.ee_pos;
    Scenario s = probe;
    const double top = ee[2] - gap_m;  // box top face
    TableSpec stand;
    stand.name = "stand";
    stand.height_m = top - 0.08;
    stand.half_size_m = {0.06, 0.06};
    stand.position_m = {ee[0], ee[1]};
    BoxSpec box;
    box.position_m = {ee[0], ee[1], stand.height_m};
    s.objects.tables.push_back(stand);
    s.objects.boxes.push_back(box);
    s.objects.capture_distance_m = 0.05;
    return s;
  }
  void Run(int steps, double finger_target) {
    for (int k = 0; k < steps; ++k) {
      for (int j = 0; j < kArm; ++j) p.SetArmTorque(j, 200.0 * (q0[j] - p.arm_q(j)) - 20.0 * p.arm_dq(j));
      for (int f = 0; f < kFingerCount; ++f) p.SetFingerTarget(f, finger_target);
      p.Advance();
      p.Prepare();
      p.StepObjects();
    }
  }
  double BoxToHand() const {
    const mjData* d = p.data();
    const int box = mj_name2id(p.model(), mjOBJ_BODY, "box");
    double s = 0;
    for (int i = 0; i < 3; ++i) s += std::pow(d->xpos[3 * box + i] - p.ee_pos()[i], 2);
    return std::sqrt(s);
  }
  std::array<double, 3> BoxPos() const {
    const double* x = p.data()->xpos + 3 * mj_name2id(p.model(), mjOBJ_BODY, "box");
    return {x[0], x[1], x[2]};
  }
  Scenario scenario;
  Physics p;
  std::array<double, kArm> q0{};
};

TEST(SimObjects, GraspOnlyWithTheGripperClosedWithinTheCaptureDistanceAndReleaseOnOpen) {
  GraspRig rig(0.02);  // grasp point 2 cm below the end effector: inside the 5 cm capture distance
  rig.Run(300, 0.0);   // open: nothing happens
  EXPECT_EQ(rig.p.objects()->grasps(), 0u);
  EXPECT_EQ(rig.p.objects()->held(), -1);
  rig.Run(300, 1.51);  // closed
  EXPECT_EQ(rig.p.objects()->grasps(), 1u);
  ASSERT_NE(rig.p.objects()->held_name(), nullptr);
  EXPECT_STREQ(rig.p.objects()->held_name(), "box");
  // Held: lift the stand away by raising the hand's target (joint 2 back by 0.3 rad); the box follows the
  // hand.
  const double held_distance = rig.BoxToHand();
  const std::array<double, 3> before = rig.BoxPos();
  rig.q0[1] += 0.3;
  rig.Run(1500, 1.51);
  EXPECT_NEAR(rig.BoxToHand(), held_distance, 0.01);  // carried rigidly (weld)
  const std::array<double, 3> after = rig.BoxPos();
  EXPECT_GT(std::hypot(after[0] - before[0], after[1] - before[1], after[2] - before[2]),
            0.05);  // it moved along
  // Opening the gripper releases it: it falls away from the hand.
  rig.Run(800, 0.0);
  EXPECT_EQ(rig.p.objects()->releases(), 1u);
  EXPECT_EQ(rig.p.objects()->held(), -1);
  EXPECT_GT(rig.BoxToHand(), held_distance + 0.05);
}

TEST(SimObjects, NoGraspBeyondTheCaptureDistance) {
  GraspRig rig(0.10);  // 10 cm below: outside 5 cm
  rig.Run(300, 1.51);
  EXPECT_EQ(rig.p.objects()->grasps(), 0u);
  EXPECT_EQ(rig.p.objects()->grasp_misses(), 1u);
  EXPECT_EQ(rig.p.objects()->held(), -1);
}

TEST(SimObjects, GraspStepAllocatesNothing) {
  GraspRig rig(0.02);
  rig.Run(10, 0.0);
  locomanip::test::AllocationGuard guard;
  rig.Run(200, 1.51);
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(rig.p.objects()->grasps(), 1u);
}

// The door alone (robot hung far away); a constant torque on the hinge for 2 s.
double DoorAngleUnderTorque(double torque_nm) {
  const Scenario s = ParseScenario(
      "base: fixed\ninitial: {base_position_m: [-3, 0, 0.5]}\n"
      "objects:\n  - {type: door, position_m: [1, 0], latch_torque_nm: 3, latch_travel_rad: 0.05,"
      " hinge_friction_nm: 0.2, hinge_damping: 0.5}\n",
      "door.yaml");
  Physics p(Description(), s, 0, 0.001);
  const int dof = p.model()->jnt_dofadr[mj_name2id(p.model(), mjOBJ_JOINT, "door_hinge")];
  for (int k = 0; k < 2000; ++k) {
    p.Prepare();
    p.StepObjects();
    const_cast<mjData*>(p.data())->qfrc_applied[dof] = torque_nm;  // opening direction is positive
    p.Advance();
  }
  p.Prepare();
  return p.objects()->JointValue(p.data(), "door");
}

TEST(SimObjects, DoorLatchHoldsBelowItsTorqueAndOpensAbove) {
  EXPECT_LT(DoorAngleUnderTorque(0.8 * 3.0), 0.05);  // held within the latch travel
  EXPECT_GT(DoorAngleUnderTorque(1.2 * 3.0), 0.5);   // released, swings open
  EXPECT_LT(DoorAngleUnderTorque(-3.0), 0.01);       // the closed stop: it does not open the other way
}

// The drawer alone, with its cup: a constant pull on the slide for 1 s.
double DrawerOpeningUnderPull(double force_n) {
  const Scenario s = ParseScenario(
      "base: fixed\ninitial: {base_position_m: [-3, 0, 0.5]}\n"
      "objects:\n  - {type: drawer, position_m: [1, 0], slide_friction_n: 2, slide_damping: 5, travel_m: 0.3}\n"
      "  - {type: cup, in_drawer: drawer, position_m: [-0.1, 0]}\n",
      "drawer.yaml");
  Physics p(Description(), s, 0, 0.001);
  const int dof = p.model()->jnt_dofadr[mj_name2id(p.model(), mjOBJ_JOINT, "drawer_slide")];
  for (int k = 0; k < 1000; ++k) {
    p.Prepare();
    p.StepObjects();
    const_cast<mjData*>(p.data())->qfrc_applied[dof] = force_n;  // opening direction is positive
    p.Advance();
  }
  p.Prepare();
  return p.objects()->JointValue(p.data(), "drawer");
}

TEST(SimObjects, DrawerHoldsBelowItsSlideFrictionAndSlidesOpenAbove) {
  EXPECT_LT(DrawerOpeningUnderPull(1.5), 0.01);
  EXPECT_GT(DrawerOpeningUnderPull(10.0), 0.1);
}

}  // namespace
}  // namespace locomanip::sim
