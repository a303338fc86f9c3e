#pragma once
// The paper's Euler–Lagrange attitude model as dense matrices: the reference the tests hold
// PC's inner loop to (PC applies M_o and C_o on the sparse W without forming them,
// core/controllers/pc_controller.cpp), so it is written for clarity, not speed:
//   M_o(eta) eta_ddot + C_o(eta, eta_dot) eta_dot = tau_o,   tau_o = W^T tau_B,
//   M_o = W^T I W,
//   C_kj = sum_i 1/2 (dM_kj/deta_i + dM_ki/deta_j - dM_ij/deta_k) eta_dot_i  (Christoffel).
// The paper's printed appendix entries are damaged, so C_o is derived from dM_o/deta here;
// tests check skew-symmetry of dM_o/dt - 2 C_o and agreement with Newton–Euler.
#include "core/types.hpp"

namespace quadtune {

struct EulerLagrangeTerms {
  Mat3 M;  ///< inertia matrix M_o(eta) [kg m^2]
  Mat3 C;  ///< Coriolis matrix C_o(eta, eta_dot) [kg m^2/s]
};

/// M_o(eta) for the diagonal inertia `I`.
Mat3 lagrangian_inertia(const Mat3& I, const Vec3& eta);

/// M_o and C_o together: they share W and its partials.
EulerLagrangeTerms euler_lagrange_terms(const Mat3& I, const Vec3& eta, const Vec3& eta_dot);

}  // namespace quadtune
