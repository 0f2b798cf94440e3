#include "wbc/whole_body/plan_sampler.hpp"

#include <algorithm>
#include <cmath>

namespace locomanip::wbc {

namespace {
// mpc/types.hpp state and input layout (xi::, ui::), repeated as offsets into the message's plain arrays.
constexpr int kP = 0, kV = 3, kTheta = 6, kOmega = 9, kQs = 18, kQsDot = 28;
constexpr int kTau = 12, kLambda = 16;

Eigen::Vector3d Vec(const double* x) { return Eigen::Vector3d(x[0], x[1], x[2]); }
}  // namespace

bool SamplePlan(const ipc::NmpcPlan& plan, int64_t t_ns, PlanSample* out) noexcept {
  const int N = static_cast<int>(std::min<uint32_t>(plan.horizon, ipc::NmpcPlan::kMaxHorizon));
  const double Ts = plan.sampling_time;
  if (N < 1 || !(Ts > 0.0)) return false;
  const double age = (t_ns - plan.state_stamp_ns) * 1e-9;
  if (age < -Ts) return false;
  const double tau = std::max(age, 0.0) / Ts;
  const int k = std::min(static_cast<int>(std::floor(tau)), N - 1);
  const double alpha = std::clamp(tau - k, 0.0, 1.0);
  const double* x0 = plan.x[k];
  const double* x1 = plan.x[k + 1];
  const auto lerp = [&](int i) -> Eigen::Vector3d { return (1.0 - alpha) * Vec(x0 + i) + alpha * Vec(x1 + i); };
  out->p = lerp(kP);
  out->v = lerp(kV);
  out->theta = lerp(kTheta);
  out->omega = lerp(kOmega);
  out->a = (Vec(x1 + kV) - Vec(x0 + kV)) / Ts;
  out->omega_dot = (Vec(x1 + kOmega) - Vec(x0 + kOmega)) / Ts;
  for (int l = 0; l < 4; ++l) out->force[static_cast<std::size_t>(l)] = Vec(plan.u[k] + 3 * l);
  for (int j = 0; j < 4; ++j) {
    out->tau_arm(j) = plan.u[k][kTau + j];
    out->q_arm(j) = (1.0 - alpha) * x0[kQs + j] + alpha * x1[kQs + j];
    out->qd_arm(j) = (1.0 - alpha) * x0[kQsDot + j] + alpha * x1[kQsDot + j];
  }
  for (int i = 0; i < 6; ++i) out->lambda_int(i) = plan.u[k][kLambda + i];
  out->contact = plan.contact[k];
  out->age_s = age;
  out->beyond_horizon = age >= N * Ts;
  return true;
}

}  // namespace locomanip::wbc
