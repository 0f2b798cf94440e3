// Claims (issue #7, the forward creep with the arm extended): the decomposition NMPC's footholds are centred
// on the whole-robot centre of mass (SRB + arm), not on the SRB's: every planned touchdown point, and every
// stage contact point of a stance that starts inside the horizon, moves by the planar offset of the composite
// CoM from the SRB CoM, computed here independently from the full 16-joint robot model; the offset follows
// the arm (a few millimetres in the carry pose, centimetres reaching forward) and scales with
// foothold.com_shift_gain (0: the footholds of before, about the SRB CoM). The key is validated like the rest
// of config/nmpc.yaml.
#include <gtest/gtest.h>

#include <cmath>

#include "config/loader/config_node.hpp"
#include "locomanip/model/algorithms.hpp"
#include "locomanip/model/description.hpp"
#include "locomanip/model/multibody.hpp"
#include "locomanip/model/ordering.hpp"
#include "locomanip/mpc/front_end.hpp"
#include "mpc_test_support.hpp"

namespace locomanip::mpc {
namespace {

constexpr double kYaw = 0.4;  // rad: a turned trunk, so the shift must be rotated with it
const Vec3 kTrunk(0.3, -0.2, 0.27);

const model::RobotDescription& Description() {
  static const model::RobotDescription d = model::LoadRobotDescription(model::DefaultRobotDescriptionPath());
  return d;
}

// Planar offset of the whole-robot CoM from the SRB CoM, from the full model (trunk + legs at the nominal
// stance + arm), i.e. without the NMPC's SRB/arm split.
Vec3 FullModelComOffset(const Eigen::Vector4d& arm_q) {
  const model::RobotDescription& d = Description();
  const model::Model<double, 16> robot = model::BuildRobotModel(d);
  model::Data<double, 16> data(robot);
  model::ConfigOf<double, 16> q = model::Neutral<double, 16>();
  q.head<3>() = kTrunk;
  q.segment<4>(3) << std::cos(0.5 * kYaw), 0.0, 0.0, std::sin(0.5 * kYaw);  // (w, x, y, z)
  for (int i = 0; i < model::kNumLegJoints; ++i) q(model::kLegQpos[i]) = d.nominal.leg_q[i];
  for (int j = 0; j < model::kNumArmJoints; ++j) q(model::kArmQpos[j]) = arm_q(j);
  model::CenterOfMass(robot, data, q);
  const Vec3 p_srb =
      kTrunk + model::RotationZYX<double>(Vec3(0, 0, kYaw)) * test::Robot().srb_parameters.p_TC_T;
  const Vec3 off = data.p_WCcm - p_srb;
  return Vec3(off.x(), off.y(), 0.0);
}

struct Planned {
  FootPositions footholds{};
  std::array<FootPositions, 8> stage_feet{};
  std::array<ContactMask, 8> stage_contact{};
  Vec3 shift = Vec3::Zero();
};

// One Prepare at t = 0.12 s of a trot started at 0 (pair A = FR, RL in stance; pair B touches down at 0.2 s,
// inside the 8-stage horizon), standing still with zero command.
Planned Plan(const Eigen::Vector4d& arm_q, double gain) {
  NmpcConfig cfg;
  cfg.foothold_com_shift_gain = gain;
  NmpcProblem problem(test::Robot(), cfg);
  NmpcFrontEnd fe(test::Robot(), cfg);
  const Mat3 R = model::RotationZYX<double>(Vec3(0, 0, kYaw));
  const Vec3 p = kTrunk + R * test::Robot().srb_parameters.p_TC_T;
  NmpcMeasurement m;
  m.time = 0.12;
  m.x = MakeConsistentState(problem.constants(), p, Vec3::Zero(), Vec3(0, 0, kYaw), Vec3::Zero(), arm_q,
                            Eigen::Vector4d::Zero());
  for (int l = 0; l < kNumFeet; ++l) {
    m.feet[l] = p + R * test::Robot().nominal_foot_C[l];
    m.feet[l].z() = 0.0;
  }
  NmpcReference ref;
  ref.arm_q = arm_q;
  EXPECT_TRUE(fe.Prepare(m, ref, problem));
  Planned out;
  out.footholds = fe.planned_footholds();
  out.shift = fe.foothold_shift();
  for (int k = 0; k < 8; ++k) {
    out.stage_feet[k] = problem.stage(k).feet;
    out.stage_contact[k] = problem.stage(k).contact;
  }
  return out;
}

const Eigen::Vector4d kCarry(0.0, 3.8, 5.6, 0.0);
const Eigen::Vector4d kReachLow(0.0, 1.25, 4.45, 0.0);  // the box top (tools/sim/README.md, arm keyframes)
const Eigen::Vector4d kReachHigh(0.0, 2.0, 5.0, 0.0);   // carrying the box
const Eigen::Vector4d kReachSide(0.9, 1.4, 4.0, 0.0);   // turned to the side: the shift has a y part

TEST(NmpcFrontEnd, FootholdsMoveWithTheWholeRobotCentreOfMass) {
  for (const Eigen::Vector4d& q : {kCarry, kReachLow, kReachHigh, kReachSide}) {
    SCOPED_TRACE(::testing::Message() << "arm_q " << q.transpose());
    const Vec3 expected = FullModelComOffset(q);
    const Planned with = Plan(q, 1.0), without = Plan(q, 0.0);
    EXPECT_NEAR((with.shift - expected).norm(), 0.0, 1e-9)
        << with.shift.transpose() << " vs " << expected.transpose();
    for (int l = 0; l < kNumFeet; ++l) {
      const Vec3 d = with.footholds[l] - without.footholds[l];
      EXPECT_NEAR((d - expected).norm(), 0.0, 1e-9) << "foot " << l << ": " << d.transpose();
    }
    // Stance feet: the measured contact point for a stance that has begun, the shifted foothold for one that
    // starts inside the horizon (pair B from 0.2 s = stage 5).
    int shifted = 0;
    for (int k = 0; k < 8; ++k) {
      for (int l = 0; l < kNumFeet; ++l) {
        if (!with.stage_contact[k][l]) continue;
        const Vec3 d = with.stage_feet[k][l] - without.stage_feet[k][l];
        const bool new_stance = (l == 1 || l == 2);
        EXPECT_NEAR((d - (new_stance ? expected : Vec3::Zero())).norm(), 0.0, 1e-9)
            << "stage " << k << " foot " << l;
        shifted += new_stance;
      }
    }
    EXPECT_EQ(shifted, 2 * 3);  // stages 5, 6, 7 × FL, RR
  }
}

TEST(NmpcFrontEnd, TheShiftIsCentimetresReachingForwardAndSmallInTheCarryPose) {
  const Mat3 R = model::RotationZYX<double>(Vec3(0, 0, kYaw));
  // In trunk axes (x forward). The creep measured before the fix was 0.11-0.16 m/s with the arm out.
  const Vec3 carry = R.transpose() * Plan(kCarry, 1.0).shift;
  const Vec3 low = R.transpose() * Plan(kReachLow, 1.0).shift;
  const Vec3 high = R.transpose() * Plan(kReachHigh, 1.0).shift;
  const Vec3 side = R.transpose() * Plan(kReachSide, 1.0).shift;
  EXPECT_LT(std::abs(carry.x()), 0.02) << carry.transpose();
  EXPECT_GT(low.x(), carry.x() + 0.02) << low.transpose();
  EXPECT_GT(high.x(), carry.x() + 0.02) << high.transpose();
  EXPECT_LT(std::abs(low.y()), 0.005);
  EXPECT_GT(std::abs(side.y()), 0.01) << side.transpose();  // joint 1 turns the arm to the side
  // Half the gain, half the shift.
  EXPECT_NEAR((Plan(kReachLow, 0.5).shift - 0.5 * Plan(kReachLow, 1.0).shift).norm(), 0.0, 1e-12);
}

TEST(NmpcFrontEnd, ZeroGainKeepsTheFootholdsOfTheSrbCentreOfMass) {
  // gain 0 = PlanContacts without a shift, as the kino-centroidal baseline calls it.
  const Planned p = Plan(kReachLow, 0.0);
  EXPECT_EQ(p.shift, Vec3::Zero());
  GaitSchedule gait(NmpcConfig{}.gait);
  std::array<Vec3, kNumFeet> neutral{};
  for (int l = 0; l < kNumFeet; ++l) neutral[l] = test::Robot().nominal_foot_C[l];
  FootholdPlanner planner(neutral, NmpcConfig{}.foothold);
  const Mat3 R = model::RotationZYX<double>(Vec3(0, 0, kYaw));
  const Vec3 c = kTrunk + R * test::Robot().srb_parameters.p_TC_T;
  FootPositions feet{}, footholds{};
  for (int l = 0; l < kNumFeet; ++l) {
    feet[l] = c + R * test::Robot().nominal_foot_C[l];
    feet[l].z() = 0.0;
  }
  std::array<double, kNumFeet> td{};
  std::array<StageParameters, 8> stages{};
  NmpcReference ref;
  PlanContacts(gait, planner, 0.12, feet, c, Vec3::Zero(), kYaw, ref, 1.0 / 60.0, 8, stages.data(), footholds,
               td);
  for (int l = 0; l < kNumFeet; ++l) EXPECT_NEAR((p.footholds[l] - footholds[l]).norm(), 0.0, 1e-12);
}

TEST(NmpcConfig, ComShiftGainIsReadAndValidated) {
  EXPECT_EQ(LoadNmpcConfig(DefaultNmpcConfigPath()).foothold_com_shift_gain,
            NmpcConfig{}.foothold_com_shift_gain);
  EXPECT_EQ(NmpcConfig{}.foothold_com_shift_gain, 1.0);
  EXPECT_EQ(ParseNmpcConfig("foothold: {com_shift_gain: 0.0}\n", "g.yaml").foothold_com_shift_gain, 0.0);
  EXPECT_EQ(ParseNmpcConfig("foothold: {feedback_gain: 0.2, com_shift_gain: 0.5}\n", "g.yaml")
                .foothold.feedback_gain,
            0.2);
  try {
    ParseNmpcConfig("horizon: 8\nfoothold:\n  com_shift_gain: -1.0\n", "bad.yaml");
    FAIL() << "negative gain accepted";
  } catch (const config::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.yaml:3"), std::string::npos) << what;
    EXPECT_NE(what.find("foothold.com_shift_gain"), std::string::npos) << what;
    EXPECT_NE(what.find("-1.0"), std::string::npos) << what;
    EXPECT_NE(what.find("expected"), std::string::npos) << what;
  }
  EXPECT_THROW(ParseNmpcConfig("foothold: {com_shift: 1.0}\n", "typo.yaml"), config::ConfigError);
}

}  // namespace
}  // namespace locomanip::mpc
