// The Ipopt side shared by every NMPC formulation solved with Ipopt (mpc::IpoptNmpcSolver and
// kinocentroidal::KinoIpoptSolver): a TNLP adapter over any problem with the NLP interface of problem.hpp,
// and the application/option/solve driver around it. Internal to the solver sources (it includes Ipopt's
// headers); the public interfaces are ipopt_solver.hpp and kinocentroidal/ipopt_solver.hpp.
//
// The problem type P provides: dims() (num_variables, num_constraints), jacobian_nonzeros(),
// hessian_nonzeros(), VariableBounds, ConstraintBounds, initial_state() (x_0, the first kNx variables, fixed
// to the measurement), EvalObjective, EvalObjectiveGradient, EvalConstraints, JacobianStructure /
// EvalJacobian, HessianStructure / EvalHessian, ColdStartGuess.
//
// RT class: not real-time (Ipopt and MUMPS allocate every solve; the reference and baseline solvers accept
// it).
#pragma once

#include <coin/IpIpoptApplication.hpp>
#include <coin/IpTNLP.hpp>

#include <chrono>
#include <cmath>
#include <functional>
#include <string>

#include "locomanip/mpc/config.hpp"
#include "locomanip/mpc/solution.hpp"
#include "locomanip/mpc/deadline_predictor.hpp"
#include "locomanip/mpc/solve_time_model.hpp"
#include "locomanip/mpc/types.hpp"

namespace locomanip::mpc::detail {

using IpoptClock = std::chrono::steady_clock;
inline double IpoptMs(IpoptClock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

// What one solve hands to the adapter and gets back from it.
struct IpoptSolveState {
  const Solution* start = nullptr;  // primal (and dual when warm) starting point
  Solution* out = nullptr;
  double eval_ms = 0.0;  // time inside the problem's evaluation callbacks
  int eval_calls = 0;
  int iterations = 0;
  Ipopt::SolverReturn solver_return = Ipopt::UNASSIGNED;
  bool finalized = false;
  double deadline_ms = 0.0;  // ≤ 0: none
  double time_cap_margin_ms = 0.0;  // the time cap stops this much before the deadline
  SolveTimeModel time_model;  // enabled: the deadline is judged on the modelled time
  DeadlinePredictor predictor;  // the time cap; it learns across solves (deadline_predictor.hpp)
  bool stopped_by_deadline = false;
  IpoptClock::time_point t_start;
};

// TNLP adapter: a thin view of the problem with its fixed sparsity.
template <class Problem>
class ProblemTnlp : public Ipopt::TNLP {
 public:
  using Index = Ipopt::Index;
  using Number = Ipopt::Number;
  explicit ProblemTnlp(Problem& p) : p_(p) {}
  IpoptSolveState state;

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
    const Solution& s = *state.start;
    if (init_x) {
      for (Index i = 0; i < n; ++i) x[i] = s.z(i);
      for (int i = 0; i < kNx; ++i) x[i] = p_.initial_state()(i);  // x_0 is fixed to the measurement
    }
    if (init_z) {
      for (Index i = 0; i < n; ++i) {
        z_L[i] = s.z_L(i);
        z_U[i] = s.z_U(i);
      }
    }
    if (init_lambda) {
      for (Index i = 0; i < m; ++i) lambda[i] = s.lambda(i);
    }
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& obj) override {
    const Timer t(state);
    obj = p_.EvalObjective(x);
    return std::isfinite(obj);
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* grad) override {
    const Timer t(state);
    p_.EvalObjectiveGradient(x, grad);
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    const Timer t(state);
    p_.EvalConstraints(x, g);
    for (Index i = 0; i < m; ++i)
      if (!std::isfinite(g[i])) return false;
    return true;
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* rows, Index* cols,
                  Number* values) override {
    const Timer t(state);
    if (values == nullptr) {
      p_.JacobianStructure(rows, cols);
    } else {
      p_.EvalJacobian(x, values);
    }
    return true;
  }
  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool, Index,
              Index* rows, Index* cols, Number* values) override {
    const Timer t(state);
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
    state.iterations = iter;
    if (state.deadline_ms > 0.0) {
      // Time cap: stop when the next iteration and the work after it would end beyond the deadline (measured
      // on the wall clock, modelled with a time model; deadline_predictor.hpp).
      const double elapsed = IpoptMs(IpoptClock::now() - state.t_start);
      if (state.predictor.StopBeforeNext(elapsed, iter, state.deadline_ms - state.time_cap_margin_ms,
                                         state.time_model)) {
        state.stopped_by_deadline = true;
        return false;
      }
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number* z_L,
                         const Number* z_U, Index m, const Number*, const Number* lambda, Number obj_value,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    state.solver_return = status;
    state.finalized = true;
    Solution& out = *state.out;
    for (Index i = 0; i < n; ++i) {
      out.z(i) = x[i];
      out.z_L(i) = z_L[i];
      out.z_U(i) = z_U[i];
    }
    for (Index i = 0; i < m; ++i) out.lambda(i) = lambda[i];
    out.has_duals = true;
    out.info.objective = obj_value;
  }

 private:
  // Times every evaluation callback so that SolveInfo can report the share of the solve spent in our
  // functions.
  struct Timer {
    explicit Timer(IpoptSolveState& s) : st(s), t0(IpoptClock::now()) { ++st.eval_calls; }
    ~Timer() { st.eval_ms += IpoptMs(IpoptClock::now() - t0); }
    IpoptSolveState& st;
    IpoptClock::time_point t0;
  };
  Problem& p_;
};

// One IpoptApplication for the solver's lifetime with the options of IpoptSettings (mpc/README.md "Solver").
class IpoptDriver {
 public:
  // Throws std::runtime_error if Ipopt cannot be initialised or rejects an option. tune_malloc: see
  // mallopt_ok().
  explicit IpoptDriver(const IpoptSettings& s);
  bool malloc_tuned() const noexcept { return malloc_tuned_; }
  void Set(const char* key, const std::string& v);
  void Set(const char* key, int v);
  void Set(const char* key, double v);
  // warm_start_init_point and mu_init for a warm or a cold start (set only when the mode changes).
  void SetMode(bool warm, const IpoptSettings& s);
  // OptimizeTNLP, then the SolveInfo contract of solution.hpp: status from Ipopt's return, an independent
  // check of the returned iterate (finite; `violation(z)` → (max constraint violation, holonomic drift)
  // recorded against s.max_constraint_violation), solve time and validity.
  void Solve(const Ipopt::SmartPtr<Ipopt::TNLP>& tnlp, IpoptSolveState& st, const IpoptSettings& s,
             const std::function<std::pair<double, double>(const double*)>& violation, Solution& out);

 private:
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app_;
  bool malloc_tuned_ = false;
  bool mode_set_ = false, last_mode_warm_ = false;
};

// One solve of either formulation: the warm start when it is usable (settings.warm_start and UsableWarmStart:
// a shifted previous solution with duals, valid or a continued iterate), else the problem's cold-start guess
// with zero multipliers in `cold`; then the driver.
template <class Problem>
const SolveInfo& SolveFromWarmOrCold(IpoptDriver& driver, const Ipopt::SmartPtr<ProblemTnlp<Problem>>& tnlp,
                                     Problem& problem, const IpoptSettings& settings, Solution& cold,
                                     const Solution* warm,
                                     const std::function<std::pair<double, double>(const double*)>& violation,
                                     Solution& out) {
  IpoptSolveState& st = tnlp->state;
  st.t_start = IpoptClock::now();
  const bool use_warm = settings.warm_start && UsableWarmStart(warm);
  if (use_warm) {
    st.start = warm;
  } else {
    problem.ColdStartGuess(cold.z.data());
    cold.z_L.setZero();
    cold.z_U.setZero();
    cold.lambda.setZero();
    st.start = &cold;
  }
  driver.SetMode(use_warm, settings);
  driver.Solve(tnlp, st, settings, violation, out);
  return out.info;
}

}  // namespace locomanip::mpc::detail
