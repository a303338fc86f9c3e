#pragma once
// Lévy-stable steps by Mantegna's algorithm (Mantegna 1994), as cuckoo search uses them
// (Yang & Deb 2009, Yang's cuckoo_search.m):
//
//   step = u / |v|^(1/beta),   u ~ N(0, sigma_u^2),   v ~ N(0, 1),
//   sigma_u = ( Gamma(1 + beta) sin(pi beta / 2)
//               / (Gamma((1 + beta) / 2) beta 2^((beta - 1) / 2)) )^(1/beta).
//
// The step is symmetric with a power-law tail P(|step| > s) ~ C s^-beta (for beta = 1.5,
// sigma_u = 0.6965745 and P(|step| > s) ~ 0.399 s^-1.5): mostly small moves, now and then
// a long jump.
#include "core/rng.hpp"

namespace quadtune {

/// Mantegna's sigma_u for the exponent beta in (0, 2).
[[nodiscard]] double mantegna_sigma_u(double beta);

/// One step; draws u first, then v (two normals, in that order).
[[nodiscard]] double levy_step(Rng& rng, double beta, double sigma_u);

}  // namespace quadtune
