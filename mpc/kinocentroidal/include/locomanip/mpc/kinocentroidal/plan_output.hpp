// The kino-centroidal plan in the layout the WBC tracks (ipc::NmpcPlan, x in mpc/types.hpp's layout): the
// WBC's CoM task follows the SRB centre of mass point of the trunk (model::SrbParameters::p_TC_T) and its
// orientation task the trunk orientation, so the baseline's planned trunk pose is converted to exactly those
// quantities:
//   x_k: p = p_T + R p_TC, ṗ = ṗ_T + ω × R p_TC, θ, ω = R ω_T (base twist of A_G at (x_k, q̇_k)), arm base
//   from
//        the trunk pose, q_s = q, q̇_s = q̇_k (x_N uses q̇_{N−1});
//   u_k: the GRFs, zero arm torques (this formulation has none: the WBC's joint PD tracks (q_s, q̇_s)), λ_int
//   = 0.
//
// RT class: noexcept, allocation-free.
#pragma once

#include "ipc/messages/plan.hpp"
#include "locomanip/mpc/kinocentroidal/problem.hpp"
#include "locomanip/mpc/solution.hpp"

namespace locomanip::mpc::kinocentroidal {

// Fills plan.x, plan.u, plan.contact and plan.feet of stages 0..N (N ≤ kMaxHorizon); other fields untouched.
void FillPlanStages(const KinoProblem& problem, const Solution& solution, ipc::NmpcPlan& plan) noexcept;

}  // namespace locomanip::mpc::kinocentroidal
