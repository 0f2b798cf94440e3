// The kino-centroidal NMPC (problem + Ipopt solver + front end) on its own model: a standing problem carries
// the whole weight, and a short closed loop with the model itself as the plant trots forward at the commanded
// speed.
#include <gtest/gtest.h>

#include <cmath>

#include "alloc_guard.hpp"
#include "locomanip/mpc/kinocentroidal/front_end.hpp"
#include "locomanip/mpc/kinocentroidal/ipopt_solver.hpp"
#include "locomanip/mpc/kinocentroidal/plan_output.hpp"
#include "locomanip/mpc/robot.hpp"

namespace locomanip::mpc::kinocentroidal {
namespace {

struct Fixture {
  model::RobotDescription description = model::LoadRobotDescription(model::DefaultRobotDescriptionPath());
  NmpcRobot robot = MakeNmpcRobot(description);
  KinoModel model{description};
  KinoConfig config = LoadKinoConfig(DefaultKinoConfigPath());
};

// The robot standing still at the nominal stance: trunk origin over the feet, arm in its carry pose.
KinoMeasurement Standing(const Fixture& f) {
  KinoMeasurement m;
  m.p = Vec3(0.0, 0.0, f.model.srb().nominal_base_height);
  m.q = f.robot.nominal_arm_q;
  const Vec3 p_C = m.p + f.model.srb().p_TC_T;
  for (int l = 0; l < kNumFeet; ++l) {
    m.feet[l] = p_C + f.robot.nominal_foot_C[l];
    m.feet[l].z() = 0.0;
  }
  return m;
}

NmpcReference StandReference(const Fixture& f) {
  NmpcReference r;
  r.height = f.robot.nominal_com_height;
  r.arm_q = f.robot.nominal_arm_q;
  return r;
}

// The NMPC in closed loop with its own model as the plant: the model's flow with u_0 held over Ts (16
// explicit sub-steps), a foot that touches down stands where the last plan put its foothold.
struct LoopResult {
  int solves = 0, invalid = 0;
  State x = State::Zero();
  double max_tilt = 0.0, v_mean = 0.0, fz_mean = 0.0;  // v_G,x and Σ f_z averaged after `average_from`
  Solution last;
  ipc::NmpcPlan plan{};
  Vec3 plan_com_expected = Vec3::Zero();
};

LoopResult RunOwnModel(Fixture& f, GaitType gait, double duration, double average_from,
                       double (*speed)(double t)) {
  f.config.gait.type = gait;
  f.config.gait.start_time = 0.5;
  KinoProblem problem(f.model, f.config);
  KinoIpoptSolver solver(problem, f.config.ipopt);
  KinoFrontEnd front(f.model, f.config, f.robot.nominal_foot_C);
  const Dims d = problem.dims();
  Solution current(d), warm(d);
  bool have_warm = false;
  KinoMeasurement m = Standing(f);
  LoopResult r;
  r.x = front.MeasuredState(m);
  State& x = r.x;
  FootPositions landed = m.feet;
  ContactMask previous = front.gait().ContactAt(0.0);
  const double Ts = f.config.sampling_time;
  int n_avg = 0;
  for (double t = 0.0; t < duration - 1e-9; t += Ts) {
    NmpcReference ref = StandReference(f);
    ref.velocity.x() = speed(t);
    const ContactMask now = front.gait().ContactAt(t);
    for (int l = 0; l < kNumFeet; ++l)
      if (now[l] && !previous[l]) landed[l] = front.planned_footholds()[l];
    previous = now;
    m.time = t;
    m.p = x.segment<3>(xi::kP);
    m.theta = x.segment<3>(xi::kTheta);
    m.q = x.segment<4>(xi::kQ);
    m.feet = landed;
    Vec3 w_T, p_dot;  // the plant's twist from its momentum and the last applied q̇
    f.model.BaseTwist(x, m.qd, &w_T, &p_dot);
    m.p_dot = p_dot;
    m.omega = model::RotationZYX<double>(m.theta) * w_T;
    EXPECT_TRUE(front.Prepare(m, ref, problem));
    const SolveInfo& info = solver.Solve(have_warm ? &warm : nullptr, current);
    ++r.solves;
    if (!info.valid) {
      ++r.invalid;
      continue;
    }
    ShiftSolution(current, warm);
    have_warm = true;
    const Input u0 = Eigen::Map<const Input>(current.z.data() + d.u_offset(0));
    for (int i = 0; i < 16; ++i) x += (Ts / 16) * f.model.Flow(x, u0, problem.stage(0).feet);
    m.qd = u0.segment<4>(ui::kQd);
    r.max_tilt = std::max({r.max_tilt, std::abs(x(xi::kTheta)), std::abs(x(xi::kTheta + 1))});
    if (t >= average_from) {
      r.v_mean += x(xi::kVG);
      for (int l = 0; l < kNumFeet; ++l) r.fz_mean += u0(3 * l + 2);
      ++n_avg;
    }
  }
  r.v_mean /= std::max(n_avg, 1);
  r.fz_mean /= std::max(n_avg, 1);
  r.last = current;
  FillPlanStages(problem, current, r.plan);
  const State x0 = Eigen::Map<const State>(current.z.data());
  r.plan_com_expected =
      x0.segment<3>(xi::kP) + model::RotationZYX<double>(x0.segment<3>(xi::kTheta)) * f.model.srb().p_TC_T;
  std::printf(
      "[ result   ] own-model closed loop: %d solves, %d invalid, x = %.3f m, mean v_G,x %.3f m/s, mean sum "
      "f_z %.2f N (weight %.2f N), max |roll|,|pitch| %.4f rad, trunk height %.4f m\n",
      r.solves, r.invalid, x(xi::kP), r.v_mean, r.fz_mean, -f.model.mass() * f.model.gravity().z(),
      r.max_tilt, x(xi::kP + 2));
  return r;
}

TEST(KinoCentroidalNmpc, StandingProblemCarriesTheWholeWeight) {
  // Standing in its own loop for 2 s, then the mean applied Σ f_z over the last 0.4 s (the decomposition
  // NMPC's open-loop test does the same: with ‖u‖²_R and no input reference a single plan from the reference
  // state sinks and front-loads the force; the applied force of the settled loop carries the weight).
  Fixture f;
  const LoopResult r = RunOwnModel(f, GaitType::kStand, 2.0, 1.6, [](double) { return 0.0; });
  const double weight = -f.model.mass() * f.model.gravity().z();
  EXPECT_EQ(r.invalid, 0);
  EXPECT_NEAR(r.fz_mean, weight, 0.01 * weight);
  Vec3 F = Vec3::Zero();
  for (int l = 0; l < kNumFeet; ++l) F += r.last.z.segment<3>(r.last.dims.u_offset(0) + 3 * l);
  EXPECT_NEAR(F.z(), weight, 0.03 * weight);
  EXPECT_LT(std::hypot(F.x(), F.y()), 0.01 * weight);
  EXPECT_LT(r.max_tilt, 1e-3);
  EXPECT_NEAR(r.x(xi::kP + 2), f.model.srb().nominal_base_height, 0.02);
}

TEST(KinoCentroidalNmpc, ClosedLoopOnItsOwnModelTrotsForwardAtTheCommandedSpeed) {
  Fixture f;
  // Trot from 0.5 s, ramp 1 → 2 s to 0.5 m/s, 3 s in all.
  const LoopResult r = RunOwnModel(f, GaitType::kTrot, 3.0, 2.2,
                                   [](double t) { return std::clamp(0.5 * (t - 1.0), 0.0, 0.5); });
  EXPECT_EQ(r.invalid, 0);
  EXPECT_NEAR(r.v_mean, 0.5, 0.1);
  EXPECT_GT(r.x(xi::kP), 0.5);  // ≥ 0.25 m during the ramp + ~0.4 m at speed
  EXPECT_LT(r.max_tilt, 0.1);
  EXPECT_NEAR(r.x(xi::kP + 2), f.model.srb().nominal_base_height, 0.03);
  // The published plan: the SRB CoM point of the trunk and zero arm torques.
  EXPECT_LT((Eigen::Map<const Vec3>(r.plan.x[0]) - r.plan_com_expected).norm(), 1e-12);
  for (int k = 0; k < f.config.horizon; ++k)
    for (int j = 0; j < 4; ++j) EXPECT_EQ(r.plan.u[k][12 + j], 0.0);
}

TEST(KinoCentroidalNmpc, PrepareEvaluationAndPlanOutputDoNotAllocate) {
  Fixture f;
  KinoProblem p(f.model, f.config);
  KinoFrontEnd fe(f.model, f.config, f.robot.nominal_foot_C);
  KinoMeasurement m = Standing(f);
  m.time = 0.3;
  m.p_dot = Vec3(0.1, 0.0, 0.0);
  NmpcReference ref = StandReference(f);
  ref.velocity.x() = 0.4;
  Solution sol(p.dims());
  Eigen::VectorXd g(p.dims().num_constraints()), lambda(p.dims().num_constraints());
  Eigen::VectorXd grad(sol.z.size()), jac(p.jacobian_nonzeros()), hess(p.hessian_nonzeros());
  lambda.setConstant(0.3);
  ipc::NmpcPlan plan{};
  ASSERT_TRUE(fe.Prepare(m, ref, p));
  p.ColdStartGuess(sol.z.data());
  p.EvalConstraints(sol.z.data(), g.data());
  locomanip::test::AllocationGuard guard;
  fe.Prepare(m, ref, p);
  p.ColdStartGuess(sol.z.data());
  const double obj = p.EvalObjective(sol.z.data());
  p.EvalObjectiveGradient(sol.z.data(), grad.data());
  p.EvalConstraints(sol.z.data(), g.data());
  p.EvalJacobian(sol.z.data(), jac.data());
  p.EvalHessian(sol.z.data(), 1.0, lambda.data(), hess.data());
  const KinoProblem::Residuals r = p.EvalResiduals(sol.z.data());
  FillPlanStages(p, sol, plan);
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_TRUE(std::isfinite(obj) && std::isfinite(r.dynamics));
  EXPECT_TRUE(jac.allFinite() && hess.allFinite());
}

// Footholds about the whole-robot CoM (foothold.com_shift_gain, as the decomposition NMPC's): with the arm
// reaching forward the planned footholds move by the planar offset of the whole-robot CoM from the SRB CoM;
// gain 0 keeps them about the SRB CoM.
TEST(KinoFrontEnd, FootholdsAreCentredOnTheWholeRobotCom) {
  Fixture f;
  f.config.gait.type = GaitType::kTrot;
  f.config.gait.start_time = 0.0;
  KinoMeasurement m = Standing(f);
  m.q = Vec4(0.0, 1.4, 4.0, 0.0);  // reaching forward (config/teleop/drawer.yaml)
  m.time = 0.05;
  NmpcReference ref = StandReference(f);
  ref.arm_q = m.q;
  auto footholds = [&](double gain) {
    KinoConfig c = f.config;
    c.foothold_com_shift_gain = gain;
    c.velocity_integral.gain = 0.0;
    KinoProblem problem(f.model, c);
    KinoFrontEnd front(f.model, c, f.robot.nominal_foot_C);
    EXPECT_TRUE(front.Prepare(m, ref, problem));
    return front.planned_footholds();
  };
  const FootPositions at_srb = footholds(0.0), at_whole = footholds(1.0);
  const Vec3 p_C = m.p + f.model.srb().p_TC_T, p_G = m.p + f.model.Kinematics(m.q).c;
  const Vec3 shift(p_G.x() - p_C.x(), p_G.y() - p_C.y(), 0.0);
  EXPECT_GT(shift.x(), 0.03);  // the arm out moves the CoM forward by centimetres
  int moved = 0;
  for (int l = 0; l < kNumFeet; ++l) {
    const Vec3 d = at_whole[l] - at_srb[l];
    ++moved;
    EXPECT_NEAR((d - shift).norm(), 0.0, 1e-9) << "foot " << l;
  }
  EXPECT_EQ(moved, 4);  // the next touchdown of every foot (stance feet: after their coming swing)
  EXPECT_DOUBLE_EQ(LoadKinoConfig(DefaultKinoConfigPath()).foothold_com_shift_gain,
                   LoadNmpcConfig(DefaultNmpcConfigPath()).foothold_com_shift_gain);
}

}  // namespace
}  // namespace locomanip::mpc::kinocentroidal
