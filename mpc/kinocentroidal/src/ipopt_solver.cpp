// KinoIpoptSolver: the kino-centroidal baseline through the decomposition NMPC's TNLP adapter and driver
// (mpc/include/locomanip/mpc/detail/ipopt_tnlp.hpp): the same options, warm start, caps and SolveInfo
// contract.
#include "locomanip/mpc/kinocentroidal/ipopt_solver.hpp"

#include <algorithm>

#include "locomanip/mpc/detail/ipopt_tnlp.hpp"

namespace locomanip::mpc::kinocentroidal {

struct KinoIpoptSolver::Impl {
  KinoProblem& problem;
  IpoptSettings settings;
  detail::IpoptDriver driver;
  Ipopt::SmartPtr<detail::ProblemTnlp<KinoProblem>> tnlp;
  Solution cold;

  Impl(KinoProblem& p, const IpoptSettings& s)
      : problem(p), settings(s), driver(s), tnlp(new detail::ProblemTnlp<KinoProblem>(p)), cold(p.dims()) {
    tnlp->state.deadline_ms = s.deadline_ms;
    tnlp->state.time_cap_margin_ms = s.time_cap_margin_ms;
    tnlp->state.time_model = s.time_model;
  }
};

KinoIpoptSolver::KinoIpoptSolver(KinoProblem& problem, const IpoptSettings& s)
    : impl_(std::make_unique<Impl>(problem, s)) {}

KinoIpoptSolver::~KinoIpoptSolver() = default;

const IpoptSettings& KinoIpoptSolver::settings() const noexcept {
  return impl_->settings;
}

const SolveInfo& KinoIpoptSolver::Solve(const Solution* warm, Solution& out) {
  Impl& m = *impl_;
  return detail::SolveFromWarmOrCold(
      m.driver, m.tnlp, m.problem, m.settings, m.cold, warm,
      [&m](const double* z) {
        const KinoProblem::Residuals r = m.problem.EvalResiduals(z);
        return std::pair{std::max({r.dynamics, r.friction, r.bounds}), 0.0};
      },
      out);
}

}  // namespace locomanip::mpc::kinocentroidal
