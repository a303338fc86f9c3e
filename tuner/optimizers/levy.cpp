#include "tuner/optimizers/levy.hpp"

#include <cmath>

#include "core/types.hpp"

namespace quadtune {

double mantegna_sigma_u(double beta) {
  const double num = std::tgamma(1.0 + beta) * std::sin(kPi * beta / 2.0);
  const double den = std::tgamma((1.0 + beta) / 2.0) * beta * std::pow(2.0, (beta - 1.0) / 2.0);
  return std::pow(num / den, 1.0 / beta);
}

double levy_step(Rng& rng, double beta, double sigma_u) {
  const double u = rng.normal() * sigma_u;
  const double v = rng.normal();
  // v = 0 exactly (probability ~2^-53) gives an infinite step; callers clip to the box.
  return u / std::pow(std::abs(v), 1.0 / beta);
}

}  // namespace quadtune
