// Declarations of the SymPy-generated SRB-core derivatives (mpc/codegen/generate_srb_core.py).
#pragma once

namespace locomanip::mpc::generated {

// w[12] = (θ, ω, τ_c, f_int), mu[12]; I, Ii = I_B and I_B⁻¹ as (xx, xy, xz, yy, yz, zz); d[3].
// Writes g[12] = ∇_w (μᵀ o) and H[72] = the rows i < 6 of ∇²_w (μᵀ o), row-major (H[12 i + j]).
void SrbCoreLagrangianDerivatives(const double* w, const double* mu, const double* I, const double* Ii,
                                  const double* d, double alpha, double beta, double* g, double* H) noexcept;

// Writes o[12] = o(w) and J[144] = ∂o/∂w, row-major (J[12 i + j] = ∂o_i/∂w_j).
void SrbCoreJacobian(const double* w, const double* I, const double* Ii, const double* d, double alpha,
                     double beta, double* o, double* J) noexcept;

}  // namespace locomanip::mpc::generated
