#include "locomanip/mpc/kinocentroidal/ipopt_solver.hpp"

#include <malloc.h>
#include <coin/IpIpoptApplication.hpp>
#include <coin/IpTNLP.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

namespace locomanip::mpc::kinocentroidal {

namespace {

using Clock = std::chrono::steady_clock;
using Ipopt::Index;
using Ipopt::Number;

double Ms(Clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

class KinoTnlp : public Ipopt::TNLP {
 public:
  explicit KinoTnlp(KinoProblem& p) : p_(p) {}

  const Solution* start = nullptr;
  Solution* out = nullptr;
  double eval_ms = 0.0;
  int eval_calls = 0;
  int iterations = 0;
  Ipopt::SolverReturn solver_return = Ipopt::UNASSIGNED;
  bool finalized = false;
  double deadline_ms = 0.0;
  bool stopped_by_deadline = false;
  Clock::time_point t_start;

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) override {
    n = p_.dims().num_variables();
    m = p_.dims().num_constraints();
    nnz_jac = p_.jacobian_nonzeros();
    nnz_h = p_.hessian_nonzeros();
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number* g_l, Number* g_u) override {
    p_.VariableBounds(x_l, x_u);
    p_.ConstraintBounds(g_l, g_u);
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U, Index m,
                          bool init_lambda, Number* lambda) override {
    if (init_x) {
      for (Index i = 0; i < n; ++i) x[i] = start->z(i);
      for (int i = 0; i < kNx; ++i) x[i] = p_.initial_state()(i);
    }
    if (init_z) {
      for (Index i = 0; i < n; ++i) {
        z_L[i] = start->z_L(i);
        z_U[i] = start->z_U(i);
      }
    }
    if (init_lambda) {
      for (Index i = 0; i < m; ++i) lambda[i] = start->lambda(i);
    }
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& obj) override {
    const Timer t(*this);
    obj = p_.EvalObjective(x);
    return std::isfinite(obj);
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* grad) override {
    const Timer t(*this);
    p_.EvalObjectiveGradient(x, grad);
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    const Timer t(*this);
    p_.EvalConstraints(x, g);
    return std::all_of(g, g + m, [](double v) { return std::isfinite(v); });
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* rows, Index* cols,
                  Number* values) override {
    const Timer t(*this);
    if (values == nullptr) {
      p_.JacobianStructure(rows, cols);
    } else {
      p_.EvalJacobian(x, values);
    }
    return true;
  }
  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool, Index,
              Index* rows, Index* cols, Number* values) override {
    const Timer t(*this);
    if (values == nullptr) {
      p_.HessianStructure(rows, cols);
    } else {
      p_.EvalHessian(x, obj_factor, lambda, values);
    }
    return true;
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number, Number, Number, Number, Number, Number,
                             Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    iterations = iter;
    if (deadline_ms > 0.0) {
      // Stop when the next iteration, at the average cost so far, would miss the deadline (as
      // IpoptNmpcSolver).
      const double elapsed = Ms(Clock::now() - t_start);
      if (elapsed + elapsed / static_cast<double>(iter + 1) > deadline_ms) {
        stopped_by_deadline = true;
        return false;
      }
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number* z_L,
                         const Number* z_U, Index m, const Number*, const Number* lambda, Number obj_value,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    solver_return = status;
    finalized = true;
    for (Index i = 0; i < n; ++i) {
      out->z(i) = x[i];
      out->z_L(i) = z_L[i];
      out->z_U(i) = z_U[i];
    }
    for (Index i = 0; i < m; ++i) out->lambda(i) = lambda[i];
    out->has_duals = true;
    out->info.objective = obj_value;
  }

 private:
  struct Timer {
    explicit Timer(KinoTnlp& t) : tnlp(t), t0(Clock::now()) { ++tnlp.eval_calls; }
    ~Timer() { tnlp.eval_ms += Ms(Clock::now() - t0); }
    KinoTnlp& tnlp;
    Clock::time_point t0;
  };
  KinoProblem& p_;
};

SolveStatus MapStatus(Ipopt::SolverReturn r, bool by_deadline) {
  switch (r) {
    case Ipopt::SUCCESS:
    case Ipopt::STOP_AT_ACCEPTABLE_POINT:
      return SolveStatus::kConverged;
    case Ipopt::MAXITER_EXCEEDED:
    case Ipopt::CPUTIME_EXCEEDED:
      return SolveStatus::kIterationCapped;
    case Ipopt::USER_REQUESTED_STOP:
      return by_deadline ? SolveStatus::kTimeCapped : SolveStatus::kNumericalFailure;
    case Ipopt::LOCAL_INFEASIBILITY:
      return SolveStatus::kInfeasible;
    case Ipopt::INVALID_NUMBER_DETECTED:
      return SolveStatus::kNonFinite;
    default:
      return SolveStatus::kNumericalFailure;
  }
}

}  // namespace

struct KinoIpoptSolver::Impl {
  KinoProblem& problem;
  IpoptSettings settings;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  Ipopt::SmartPtr<KinoTnlp> tnlp;
  Solution cold;
  int mode = -1;  // last warm_start_init_point set: 0 cold, 1 warm

  Impl(KinoProblem& p, const IpoptSettings& s) : problem(p), settings(s), cold(p.dims()) {}
  template <typename V>
  void Set(const char* key, const V& v) {
    bool ok = false;
    if constexpr (std::is_same_v<V, std::string>) {
      ok = app->Options()->SetStringValue(key, v);
    } else if constexpr (std::is_integral_v<V>) {
      ok = app->Options()->SetIntegerValue(key, v);
    } else {
      ok = app->Options()->SetNumericValue(key, v);
    }
    if (!ok) throw std::runtime_error(std::string("Ipopt rejected option ") + key);
  }
};

KinoIpoptSolver::KinoIpoptSolver(KinoProblem& problem, const IpoptSettings& s)
    : impl_(std::make_unique<Impl>(problem, s)) {
  if (s.tune_malloc) {
    mallopt(M_MMAP_THRESHOLD,
            32 * 1024 * 1024);  // keep Ipopt's freed work arrays in the process (ipopt_solver.cpp)
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
  }
  Impl& m = *impl_;
  m.app = IpoptApplicationFactory();
  m.Set("sb", std::string("yes"));
  m.Set("print_level", s.print_level);
  if (m.app->Initialize() != Ipopt::Solve_Succeeded) throw std::runtime_error("Ipopt failed to initialise");
  // The options of mpc::IpoptNmpcSolver (mpc/README.md "Solver"), from the same IpoptSettings.
  m.Set("linear_solver", std::string("mumps"));
  m.Set("hessian_approximation", std::string("exact"));
  m.Set("max_iter", s.max_iterations);
  m.Set("tol", s.tolerance);
  m.Set("constr_viol_tol", s.constraint_tolerance);
  m.Set("acceptable_iter", 0);
  m.Set("mu_strategy", s.mu_strategy);
  m.Set("mumps_mem_percent", s.mumps_mem_percent);
  m.Set("mumps_permuting_scaling", s.mumps_permuting_scaling);
  m.Set("mumps_scaling", s.mumps_scaling);
  m.Set("mumps_pivot_order", s.mumps_pivot_order);
  m.Set("nlp_scaling_method", s.nlp_scaling_method);
  m.Set("fixed_variable_treatment", std::string("make_parameter"));
  m.Set("warm_start_bound_push", s.warm_start_bound_push);
  m.Set("warm_start_slack_bound_push", s.warm_start_bound_push);
  m.Set("warm_start_mult_bound_push", s.warm_start_mult_bound_push);
  m.tnlp = new KinoTnlp(problem);
  m.tnlp->deadline_ms = s.deadline_ms;
}

KinoIpoptSolver::~KinoIpoptSolver() = default;

const IpoptSettings& KinoIpoptSolver::settings() const noexcept {
  return impl_->settings;
}

const SolveInfo& KinoIpoptSolver::Solve(const Solution* warm, Solution& out) {
  Impl& m = *impl_;
  KinoTnlp& t = *m.tnlp;
  const auto t0 = Clock::now();
  const bool use_warm = m.settings.warm_start && warm != nullptr && warm->has_duals && warm->info.valid;
  if (use_warm) {
    t.start = warm;
  } else {
    m.problem.ColdStartGuess(m.cold.z.data());
    m.cold.z_L.setZero();
    m.cold.z_U.setZero();
    m.cold.lambda.setZero();
    t.start = &m.cold;
  }
  if (m.mode != (use_warm ? 1 : 0)) {
    m.Set("warm_start_init_point", std::string(use_warm ? "yes" : "no"));
    m.Set("mu_init", use_warm ? m.settings.mu_init : m.settings.cold_mu_init);
    m.mode = use_warm ? 1 : 0;
  }
  t.out = &out;
  t.eval_ms = 0.0;
  t.eval_calls = 0;
  t.iterations = 0;
  t.finalized = false;
  t.stopped_by_deadline = false;
  t.solver_return = Ipopt::UNASSIGNED;
  t.t_start = t0;
  out.info = SolveInfo{};
  Ipopt::ApplicationReturnStatus code = Ipopt::Internal_Error;
  try {
    code = m.app->OptimizeTNLP(m.tnlp);
  } catch (...) {
    code = Ipopt::Unrecoverable_Exception;
  }
  SolveInfo& info = out.info;
  info.solver_code = static_cast<int>(code);
  info.iterations = t.iterations;
  info.eval_ms = t.eval_ms;
  info.eval_calls = t.eval_calls;
  if (!t.finalized) {
    info.status =
        code == Ipopt::Invalid_Number_Detected ? SolveStatus::kNonFinite : SolveStatus::kNumericalFailure;
    out.has_duals = false;
  } else {
    info.status = MapStatus(t.solver_return, t.stopped_by_deadline);
    if (!out.z.allFinite() || !out.lambda.allFinite() || !std::isfinite(info.objective)) {
      info.status = SolveStatus::kNonFinite;
    } else {
      const KinoProblem::Residuals r = m.problem.EvalResiduals(out.z.data());
      RecordViolation(std::max({r.dynamics, r.friction, r.bounds}), 0.0, m.settings.max_constraint_violation,
                      info);
    }
  }
  info.solve_ms = Ms(Clock::now() - t0);
  FinishSolveInfo(m.settings.deadline_ms, info);
  return info;
}

}  // namespace locomanip::mpc::kinocentroidal
