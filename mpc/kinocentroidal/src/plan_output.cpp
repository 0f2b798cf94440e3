#include "locomanip/mpc/kinocentroidal/plan_output.hpp"

#include <Eigen/Dense>

#include "locomanip/model/floating_arm.hpp"

namespace locomanip::mpc::kinocentroidal {

void FillPlanStages(const KinoProblem& problem, const Solution& solution, ipc::NmpcPlan& plan) noexcept {
  const Dims& d = problem.dims();
  const KinoModel& model = problem.model();
  const Vec3& p_TC = model.srb().p_TC_T;
  const Vec3& p_TBo = model.srb().p_TBo_T;
  for (int k = 0; k <= d.N; ++k) {
    const State x = Eigen::Map<const State>(solution.z.data() + d.x_offset(k));
    const Input u = Eigen::Map<const Input>(solution.z.data() + d.u_offset(k < d.N ? k : d.N - 1));
    const Vec3 th = x.segment<3>(xi::kTheta), p = x.segment<3>(xi::kP);
    const Vec4 qd = u.segment<4>(ui::kQd);
    Vec3 w_T, p_dot;
    model.BaseTwist(x, qd, &w_T, &p_dot);
    const Mat3 R = model::RotationZYX<double>(th);
    const Vec3 w = R * w_T, r_C = R * p_TC, r_B = R * p_TBo;
    double* o = plan.x[k];
    Eigen::Map<mpc::StateVector> out(o);
    out.setZero();
    out.segment<3>(mpc::xi::kP) = p + r_C;
    out.segment<3>(mpc::xi::kV) = p_dot + w.cross(r_C);
    out.segment<3>(mpc::xi::kTheta) = th;
    out.segment<3>(mpc::xi::kOmega) = w;
    out.segment<3>(mpc::xi::kPb) = p + r_B;
    out.segment<3>(mpc::xi::kThetaB) = th;
    out.segment<4>(mpc::xi::kQs) = x.segment<4>(xi::kQ);
    out.segment<3>(mpc::xi::kPbDot) = p_dot + w.cross(r_B);
    out.segment<3>(mpc::xi::kThetaBDot) = model::EulerRatesToWorldAngularVelocity<double>(th).inverse() * w;
    out.segment<4>(mpc::xi::kQsDot) = qd;
  }
  for (int k = 0; k < d.N; ++k) {
    const Input u = Eigen::Map<const Input>(solution.z.data() + d.u_offset(k));
    Eigen::Map<mpc::InputVector> out(plan.u[k]);
    out.setZero();
    out.segment<12>(mpc::ui::kF) = u.segment<12>(ui::kF);
    const StageParameters& sp = problem.stage(k);
    uint8_t bits = 0;
    for (int l = 0; l < kNumFeet; ++l) {
      if (sp.contact[l]) bits |= static_cast<uint8_t>(1u << l);
      for (int a = 0; a < 3; ++a) plan.feet[k][l][a] = sp.feet[l](a);
    }
    plan.contact[k] = bits;
  }
}

}  // namespace locomanip::mpc::kinocentroidal
