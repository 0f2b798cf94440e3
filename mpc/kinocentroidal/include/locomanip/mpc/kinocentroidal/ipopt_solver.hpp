// Ipopt 3.11.9 (MUMPS) on KinoProblem, the same infrastructure as mpc::IpoptNmpcSolver: one IpoptApplication
// for the solver's lifetime, a TNLP adapter with fixed sparsity and exact derivatives, fixed variables as
// parameters (x_0, swing forces), warm start from the shifted previous primal-dual solution
// (mpc::ShiftSolution), the iteration cap and optional deadline of mpc::IpoptSettings, and the SolveStatus /
// SolveInfo / validity contract of mpc/solution.hpp (RecordViolation, FinishSolveInfo).
//
// RT class: Solve is NOT allocation-free (Ipopt/MUMPS allocate every solve, as for the reference solver).
#pragma once

#include <memory>

#include "locomanip/mpc/kinocentroidal/problem.hpp"
#include "locomanip/mpc/solution.hpp"

namespace locomanip::mpc::kinocentroidal {

class KinoIpoptSolver {
 public:
  // Throws std::runtime_error if Ipopt cannot be initialised or rejects an option.
  KinoIpoptSolver(KinoProblem& problem, const IpoptSettings& settings);
  ~KinoIpoptSolver();
  KinoIpoptSolver(const KinoIpoptSolver&) = delete;
  KinoIpoptSolver& operator=(const KinoIpoptSolver&) = delete;

  // `warm`: null (cold start from KinoProblem::ColdStartGuess) or a shifted previous valid solution.
  const SolveInfo& Solve(const Solution* warm, Solution& out);
  const IpoptSettings& settings() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace locomanip::mpc::kinocentroidal
