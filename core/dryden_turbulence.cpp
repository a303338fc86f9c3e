#include "core/dryden_turbulence.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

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

// Companion form of H(s) = K beta (beta + sqrt(3) s) / (s + beta)^2, beta = V / L, driven by
// unit-intensity white noise n:  x1' = x2,  x2' = -beta^2 x1 - 2 beta x2 + n,
// y = K (beta^2 x1 + sqrt(3) beta x2). Its stationary covariance is diagonal,
// P = diag(1 / (4 beta^3), 1 / (4 beta)), so var y = K^2 beta and K = sigma / sqrt(beta).
DrydenTurbulence::Second DrydenTurbulence::make_second(double sigma, double L, double V,
                                                       double dt) {
  Second f;
  const double beta = V / L;
  const double K = sigma / std::sqrt(beta);
  f.c1 = K * beta * beta;
  f.c2 = K * std::sqrt(3.0) * beta;
  f.p11 = 1.0 / (4.0 * beta * beta * beta);
  f.p22 = 1.0 / (4.0 * beta);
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

void DrydenTurbulence::start(Second& f, Rng& rng) {
  f.x1 = std::sqrt(f.p11) * rng.normal();
  f.x2 = std::sqrt(f.p22) * rng.normal();
}

double DrydenTurbulence::advance(Second& f, Rng& rng) {
  const double n1 = rng.normal();
  const double n2 = rng.normal();
  const double x1 = f.phi[0][0] * f.x1 + f.phi[0][1] * f.x2 + f.chol[0][0] * n1;
  const double x2 = f.phi[1][0] * f.x1 + f.phi[1][1] * f.x2 + f.chol[1][0] * n1 + f.chol[1][1] * n2;
  f.x1 = x1;
  f.x2 = x2;
  return f.c1 * f.x1 + f.c2 * f.x2;
}

DrydenTurbulence::DrydenTurbulence(const DrydenOptions& options) : options_(options) {
  if (auto err = options_.validate()) throw std::invalid_argument(*err);
  params_ = dryden_parameters(options_);
  const double V = params_.airspeed;
  a_u_ = std::exp(-V * options_.dt / params_.L_u);
  // sqrt(1 - a^2) through expm1: exact stationary variance even when a is within 1e-6 of 1.
  b_u_ = params_.sigma_u * std::sqrt(-std::expm1(-2.0 * V * options_.dt / params_.L_u));
  v_ = make_second(params_.sigma_v, params_.L_v, V, options_.dt);
  w_ = make_second(params_.sigma_w, params_.L_w, V, options_.dt);
  cos_h_ = std::cos(options_.heading);
  sin_h_ = std::sin(options_.heading);
  reset();
}

void DrydenTurbulence::reset() {
  rng_u_.reseed(derive_seed(options_.seed, {kDrydenStream, 0}));
  rng_v_.reseed(derive_seed(options_.seed, {kDrydenStream, 1}));
  rng_w_.reseed(derive_seed(options_.seed, {kDrydenStream, 2}));
  k_ = 0;
  u_ = params_.sigma_u * rng_u_.normal();
  start(v_, rng_v_);
  start(w_, rng_w_);
  uvw_ = Vec3(u_, v_.c1 * v_.x1 + v_.c2 * v_.x2, w_.c1 * w_.x1 + w_.c2 * w_.x2);
  update_output();
}

void DrydenTurbulence::step() {
  u_ = a_u_ * u_ + b_u_ * rng_u_.normal();
  uvw_ = Vec3(u_, advance(v_, rng_v_), advance(w_, rng_w_));
  ++k_;
  update_output();
}

void DrydenTurbulence::update_output() {
  gust_I_ = Vec3(cos_h_ * uvw_.x() - sin_h_ * uvw_.y(), sin_h_ * uvw_.x() + cos_h_ * uvw_.y(),
                 uvw_.z());
}

}  // namespace quadtune
