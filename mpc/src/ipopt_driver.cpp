// The Ipopt application and solve driver shared by the NMPC formulations (detail/ipopt_tnlp.hpp).
#include <malloc.h>

#include <cstdlib>
#include <stdexcept>

#include "locomanip/mpc/detail/ipopt_tnlp.hpp"

namespace locomanip::mpc::detail {

namespace {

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

void IpoptDriver::Set(const char* key, const std::string& v) {
  if (!app_->Options()->SetStringValue(key, v))
    throw std::runtime_error(std::string("Ipopt rejected option ") + key);
}
void IpoptDriver::Set(const char* key, int v) {
  if (!app_->Options()->SetIntegerValue(key, v))
    throw std::runtime_error(std::string("Ipopt rejected option ") + key);
}
void IpoptDriver::Set(const char* key, double v) {
  if (!app_->Options()->SetNumericValue(key, v))
    throw std::runtime_error(std::string("Ipopt rejected option ") + key);
}

IpoptDriver::IpoptDriver(const IpoptSettings& s) {
  if (s.tune_malloc) {
    // Keep freed heap memory in the process: Ipopt and MUMPS allocate and free their work arrays every solve,
    // and returning them to the kernel costs page faults on the next solve (platform.md; measured in
    // mpc/README.md).
    const bool a = mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024) == 1;
    const bool b = mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1;
    malloc_tuned_ = a && b;
  }
  app_ = IpoptApplicationFactory();
  Set("sb", std::string("yes"));
  Set("print_level", s.print_level);
  if (app_->Initialize() != Ipopt::Solve_Succeeded) throw std::runtime_error("Ipopt failed to initialise");
  Set("linear_solver", std::string("mumps"));  // never ma97: this Ipopt build calls exit(1) with it
  Set("hessian_approximation", std::string("exact"));
  Set("max_iter", s.max_iterations);
  Set("tol", s.tolerance);
  Set("constr_viol_tol", s.constraint_tolerance);
  Set("acceptable_iter", 0);  // no early stop at "acceptable" levels: converge or hit the cap
  Set("mu_strategy", s.mu_strategy);
  Set("mumps_mem_percent", s.mumps_mem_percent);
  Set("mumps_permuting_scaling", s.mumps_permuting_scaling);
  Set("mumps_scaling", s.mumps_scaling);
  Set("mumps_pivot_order", s.mumps_pivot_order);
  Set("nlp_scaling_method", s.nlp_scaling_method);
  Set("fixed_variable_treatment", std::string("make_parameter"));
  Set("warm_start_bound_push", s.warm_start_bound_push);
  Set("warm_start_slack_bound_push", s.warm_start_bound_push);
  Set("warm_start_mult_bound_push", s.warm_start_mult_bound_push);
  // Measurement hook (mpc/README.md "Solver options"): LOCOMANIP_IPOPT_EXTRA="name=value;name=value" sets
  // further Ipopt options (integer, number or string by syntax) for option studies with the benchmark.
  if (const char* extra = std::getenv("LOCOMANIP_IPOPT_EXTRA"); extra != nullptr) {
    const std::string all(extra);
    std::size_t pos = 0;
    while (pos < all.size()) {
      std::size_t end = all.find(';', pos);
      if (end == std::string::npos) end = all.size();
      const std::string item = all.substr(pos, end - pos);
      const std::size_t eq = item.find('=');
      if (eq != std::string::npos) {
        const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
        char* tail = nullptr;
        const long iv = std::strtol(value.c_str(), &tail, 10);
        if (tail && *tail == '\0') {
          Set(key.c_str(), static_cast<int>(iv));
        } else {
          const double dv = std::strtod(value.c_str(), &tail);
          if (tail && *tail == '\0')
            Set(key.c_str(), dv);
          else
            Set(key.c_str(), value);
        }
      }
      pos = end + 1;
    }
  }
}

void IpoptDriver::SetMode(bool warm, const IpoptSettings& s) {
  if (mode_set_ && warm == last_mode_warm_) return;
  Set("warm_start_init_point", std::string(warm ? "yes" : "no"));
  Set("mu_init", warm ? s.mu_init : s.cold_mu_init);
  last_mode_warm_ = warm;
  mode_set_ = true;
}

void IpoptDriver::Solve(const Ipopt::SmartPtr<Ipopt::TNLP>& tnlp, IpoptSolveState& st, const IpoptSettings& s,
                        const std::function<std::pair<double, double>(const double*)>& violation,
                        Solution& out) {
  st.out = &out;
  st.eval_ms = 0.0;
  st.eval_calls = 0;
  st.iterations = 0;
  st.finalized = false;
  st.stopped_by_deadline = false;
  st.solver_return = Ipopt::UNASSIGNED;
  out.info = SolveInfo{};
  Ipopt::ApplicationReturnStatus code = Ipopt::Internal_Error;
  st.predictor.BeginSolve();
  try {
    code = app_->OptimizeTNLP(tnlp);
  } catch (...) {
    code = Ipopt::Unrecoverable_Exception;
  }
  SolveInfo& info = out.info;
  info.solver_code = static_cast<int>(code);
  info.iterations = st.iterations;
  info.eval_ms = st.eval_ms;
  info.eval_calls = st.eval_calls;
  if (!st.finalized) {
    info.status =
        code == Ipopt::Invalid_Number_Detected ? SolveStatus::kNonFinite : SolveStatus::kNumericalFailure;
    out.has_duals = false;
  } else {
    info.status = MapStatus(st.solver_return, st.stopped_by_deadline);
    // Independent checks of the returned iterate: finiteness and the constraint violation recomputed here.
    if (!out.z.allFinite() || !out.lambda.allFinite() || !std::isfinite(info.objective)) {
      info.status = SolveStatus::kNonFinite;
    } else {
      const auto [max_violation, drift] = violation(out.z.data());
      RecordViolation(max_violation, drift, s.max_constraint_violation, info);
    }
  }
  const double wall_ms = IpoptMs(IpoptClock::now() - st.t_start);
  st.predictor.EndSolve(wall_ms);  // learns only after a measured time cap (deadline_predictor.hpp)
  info.solve_ms = st.time_model.enabled ? st.time_model.Ms(info.iterations) : wall_ms;
  FinishSolveInfo(s.deadline_ms, info);
}

}  // namespace locomanip::mpc::detail
