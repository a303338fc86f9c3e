#include "core/dryden_turbulence.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/rng.hpp"

namespace quadtune {

namespace {

constexpr double kFt = 0.3048;  // m per ft: the specification's formulas are in ft
// Stream tags for derive_seed: each component has its own generator, so a component's series
// does not depend on how many numbers the others consume.
constexpr std::uint64_t kDrydenStream = 0x44727964656E0000ull;

std::optional<std::string> fail(const std::string& key, const char* field, double value,
                                const char* want) {
  std::ostringstream os;
  os << key << "." << field << " = " << value << ": " << want;
  return os.str();
}

// g_n(x) = int_0^1 s^n e^{-x s} ds, so int_0^h tau^n e^{-c tau} dtau = h^{n+1} g_n(c h).
// The closed form n!/x^{n+1} (1 - e^{-x} sum_{k<=n} x^k/k!) cancels catastrophically for small
// x (a 1 ms step against time constants of seconds), where the alternating series is exact.
double g_n(int n, double x) {
  if (x < 1.0) {
    double sum = 0.0, term = 1.0;  // term = (-x)^j / j!
    for (int j = 0; j < 40; ++j) {
      sum += term / static_cast<double>(n + j + 1);
      term *= -x / static_cast<double>(j + 1);
    }
    return sum;
  }
  double partial = 0.0, term = 1.0, fact = 1.0;
  for (int k = 0; k <= n; ++k) {
    partial += term;
    term *= x / static_cast<double>(k + 1);
    if (k > 0) fact *= static_cast<double>(k);
  }
  return fact / std::pow(x, n + 1) * (1.0 - std::exp(-x) * partial);
}

}  // namespace

std::optional<std::string> DrydenOptions::validate() const {
  if (!(std::isfinite(w20) && w20 >= 0.0)) return fail(key, "w20", w20, "must be finite and >= 0");
  if (!(std::isfinite(altitude) && altitude > 0.0 && altitude <= kDrydenMaxAltitude))
    return fail(key, "altitude", altitude,
                "must be in (0, 304.8] m (the low-altitude model ends at 1000 ft)");
  if (!(std::isfinite(airspeed) && airspeed >= 0.0))
    return fail(key, "airspeed", airspeed, "must be finite and >= 0");
  if (!std::isfinite(heading)) return fail(key, "heading", heading, "must be finite");
  if (!(std::isfinite(dt) && dt > 0.0)) return fail(key, "dt", dt, "must be finite and > 0");
  if (!(std::isfinite(altitude_floor) && altitude_floor > 0.0 &&
        altitude_floor <= kDrydenMaxAltitude))
    return fail(key, "altitude_floor", altitude_floor, "must be in (0, 304.8] m");
  if (!(std::isfinite(airspeed_floor) && airspeed_floor > 0.0))
    return fail(key, "airspeed_floor", airspeed_floor, "must be finite and > 0");
  return std::nullopt;
}

DrydenParameters dryden_parameters(const DrydenOptions& o) {
  DrydenParameters p;
  p.altitude = std::max(o.altitude, o.altitude_floor);
  p.airspeed = std::max(o.airspeed, o.airspeed_floor);
  const double h_ft = p.altitude / kFt;
  const double s = 0.177 + 0.000823 * h_ft;
  p.L_w = p.altitude;
  p.L_u = p.L_v = h_ft / std::pow(s, 1.2) * kFt;
  p.sigma_w = 0.1 * o.w20;
  p.sigma_u = p.sigma_v = p.sigma_w / std::pow(s, 0.4);
  return p;
}

namespace {

// Companion form of H(s) = K beta (beta + sqrt(3) s) / (s + beta)^2, beta = V / L, driven by
// unit-intensity white noise n:  x1' = x2,  x2' = -beta^2 x1 - 2 beta x2 + n,
// y = K (beta^2 x1 + sqrt(3) beta x2). Its stationary covariance is diagonal,
// P = diag(1 / (4 beta^3), 1 / (4 beta)), so var y = K^2 beta and K = sigma / sqrt(beta).
DrydenCoefficients::Second make_second(double sigma, double L, double V, double dt) {
  DrydenCoefficients::Second f;
  const double beta = V / L;
  const double K = sigma / std::sqrt(beta);
  f.c1 = K * beta * beta;
  f.c2 = K * std::sqrt(3.0) * beta;
  f.sd1 = std::sqrt(1.0 / (4.0 * beta * beta * beta));
  f.sd2 = std::sqrt(1.0 / (4.0 * beta));
  // Double pole: e^{A dt} = e^{-beta dt} (I + (A + beta I) dt).
  const double e = std::exp(-beta * dt);
  f.phi[0][0] = e * (1.0 + beta * dt);
  f.phi[0][1] = e * dt;
  f.phi[1][0] = -e * beta * beta * dt;
  f.phi[1][1] = e * (1.0 - beta * dt);
  // Q = int_0^dt e^{A t} B B^T e^{A^T t} dt with e^{A t} B = e^{-beta t} (t, 1 - beta t).
  // Computed from the integrals rather than as P - Phi P Phi^T, whose cancellation would
  // leave the smallest eigenvalue (~dt^3) below rounding for a 1 ms step.
  const double x = 2.0 * beta * dt;
  const double I0 = dt * g_n(0, x);
  const double I1 = dt * dt * g_n(1, x);
  const double I2 = dt * dt * dt * g_n(2, x);
  const double q11 = I2;
  const double q12 = I1 - beta * I2;
  const double q22 = I0 - 2.0 * beta * I1 + beta * beta * I2;
  f.chol[0][0] = std::sqrt(q11);
  f.chol[1][0] = f.chol[0][0] > 0.0 ? q12 / f.chol[0][0] : 0.0;
  f.chol[1][1] = std::sqrt(std::max(0.0, q22 - f.chol[1][0] * f.chol[1][0]));
  return f;
}

}  // namespace

DrydenCoefficients dryden_coefficients(const DrydenOptions& options) {
  if (auto err = options.validate()) throw std::invalid_argument(*err);
  DrydenCoefficients c;
  c.params = dryden_parameters(options);
  const DrydenParameters& p = c.params;
  const double V = p.airspeed;
  c.a_u = std::exp(-V * options.dt / p.L_u);
  // sqrt(1 - a^2) through expm1: exact stationary variance even when a is within 1e-6 of 1.
  c.b_u = p.sigma_u * std::sqrt(-std::expm1(-2.0 * V * options.dt / p.L_u));
  c.v = make_second(p.sigma_v, p.L_v, V, options.dt);
  c.w = make_second(p.sigma_w, p.L_w, V, options.dt);
  c.cos_h = std::cos(options.heading);
  c.sin_h = std::sin(options.heading);
  for (std::uint64_t j = 0; j < 3; ++j) c.seed[j] = derive_seed(options.seed, {kDrydenStream, j});
  return c;
}

}  // namespace quadtune
