// IpoptNmpcSolver: the decomposition NMPC through the shared TNLP adapter and driver (detail/ipopt_tnlp.hpp).
#include "locomanip/mpc/ipopt_solver.hpp"

#include <algorithm>

#include "locomanip/mpc/detail/ipopt_tnlp.hpp"

namespace locomanip::mpc {

struct IpoptNmpcSolver::Impl {
  NmpcProblem& problem;
  IpoptSettings settings;
  detail::IpoptDriver driver;
  Ipopt::SmartPtr<detail::ProblemTnlp<NmpcProblem>> tnlp;
  Solution cold;

  Impl(NmpcProblem& p, const IpoptSettings& s)
      : problem(p), settings(s), driver(s), tnlp(new detail::ProblemTnlp<NmpcProblem>(p)), cold(p.dims()) {
    tnlp->state.deadline_ms = s.deadline_ms;
    tnlp->state.time_cap_margin_ms = s.time_cap_margin_ms;
    tnlp->state.time_model = s.time_model;
  }
};

IpoptNmpcSolver::IpoptNmpcSolver(NmpcProblem& problem, const IpoptSettings& s)
    : impl_(std::make_unique<Impl>(problem, s)) {}

IpoptNmpcSolver::~IpoptNmpcSolver() = default;

void IpoptNmpcSolver::set_max_iterations(int n) {
  impl_->settings.max_iterations = n;
  impl_->driver.Set("max_iter", n);
}
void IpoptNmpcSolver::set_deadline_ms(double ms) noexcept {
  impl_->settings.deadline_ms = ms;
  impl_->tnlp->state.deadline_ms = ms;
}
const IpoptSettings& IpoptNmpcSolver::settings() const noexcept {
  return impl_->settings;
}
bool IpoptNmpcSolver::malloc_tuned() const noexcept {
  return impl_->driver.malloc_tuned();
}

const SolveInfo& IpoptNmpcSolver::Solve(const Solution* warm, Solution& out) {
  Impl& m = *impl_;
  return detail::SolveFromWarmOrCold(
      m.driver, m.tnlp, m.problem, m.settings, m.cold, warm,
      [&m](const double* z) {
        const NmpcProblem::Residuals r = m.problem.EvalResiduals(z);
        return std::pair{std::max({r.dynamics, r.holonomic, r.friction, r.bounds, 0.0}), r.phi};
      },
      out);
}

}  // namespace locomanip::mpc
