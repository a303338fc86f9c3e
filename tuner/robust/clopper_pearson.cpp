#include "tuner/robust/clopper_pearson.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace quadtune {

namespace {

// Continued fraction of I_x(a, b) / front, modified Lentz; converges for x < (a+1)/(a+b+2)
// in O(sqrt(max(a, b))) terms, hence the iteration cap grows with the arguments.
double beta_continued_fraction(double a, double b, double x) {
  constexpr double tiny = 1e-300;
  constexpr double eps = 1e-16;
  const int max_iter = 1000 + static_cast<int>(10.0 * std::sqrt(std::max(a, b)));
  const double qab = a + b, qap = a + 1.0, qam = a - 1.0;
  double c = 1.0;
  double d = 1.0 - qab * x / qap;
  if (std::abs(d) < tiny) d = tiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= max_iter; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1.0 + aa * d;
    if (std::abs(d) < tiny) d = tiny;
    c = 1.0 + aa / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1.0 + aa * d;
    if (std::abs(d) < tiny) d = tiny;
    c = 1.0 + aa / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1.0) < eps) break;
  }
  return h;
}

void check(std::uint64_t failures, std::uint64_t runs, double confidence) {
  if (runs == 0) throw std::invalid_argument("clopper_pearson: runs must be >= 1");
  if (failures > runs)
    throw std::invalid_argument("clopper_pearson: " + std::to_string(failures) +
                                " failures in " + std::to_string(runs) + " runs");
  ClopperPearsonOptions o;
  o.confidence = confidence;
  if (auto err = o.validate()) throw std::invalid_argument(*err);
}

// The p in [0, 1] where the decreasing function f(p) = binomial_cdf(k, n, p) crosses target.
// Bisection halves until the interval is one double wide: the CDF's own rounding (~1e-15)
// cannot then move the answer by more than its conditioning allows, and no derivative of a
// possibly flat CDF is needed.
double solve_cdf(std::uint64_t k, std::uint64_t n, double target) {
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 2000; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    if (binomial_cdf(k, n, mid) > target)
      lo = mid;
    else
      hi = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

std::optional<std::string> ClopperPearsonOptions::validate() const {
  if (confidence > 0.0 && confidence < 1.0) return std::nullopt;
  std::ostringstream os;
  os << key << ".confidence = " << confidence << ": must be in (0, 1)";
  return os.str();
}

double regularized_incomplete_beta(double a, double b, double x) {
  if (!(a > 0.0 && b > 0.0) || !(x >= 0.0 && x <= 1.0))
    return std::numeric_limits<double>::quiet_NaN();
  if (x == 0.0) return 0.0;
  if (x == 1.0) return 1.0;
  const double log_front =
      std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  const double front = std::exp(log_front);
  if (x < (a + 1.0) / (a + b + 2.0)) return front * beta_continued_fraction(a, b, x) / a;
  return 1.0 - front * beta_continued_fraction(b, a, 1.0 - x) / b;
}

double binomial_cdf(std::uint64_t k, std::uint64_t n, double p) {
  if (k >= n) return 1.0;
  if (p <= 0.0) return 1.0;
  if (p >= 1.0) return 0.0;
  if (k == 0) return std::exp(static_cast<double>(n) * std::log1p(-p));
  return regularized_incomplete_beta(static_cast<double>(n - k), static_cast<double>(k + 1),
                                     1.0 - p);
}

double clopper_pearson_upper(std::uint64_t failures, std::uint64_t runs, double confidence) {
  check(failures, runs, confidence);
  if (failures == runs) return 1.0;
  const double alpha = 1.0 - confidence;
  // The closed form for no failures avoids the bisection where it is needed most often.
  if (failures == 0) return -std::expm1(std::log(alpha) / static_cast<double>(runs));
  return solve_cdf(failures, runs, alpha);
}

double clopper_pearson_lower(std::uint64_t failures, std::uint64_t runs, double confidence) {
  check(failures, runs, confidence);
  if (failures == 0) return 0.0;
  const double alpha = 1.0 - confidence;
  if (failures == runs) return std::exp(std::log(alpha) / static_cast<double>(runs));
  // P(X >= k | p_L) = alpha  <=>  P(X <= k - 1 | p_L) = 1 - alpha.
  return solve_cdf(failures - 1, runs, confidence);
}

FailureBound failure_bound(std::uint64_t failures, std::uint64_t runs,
                           const ClopperPearsonOptions& options) {
  if (auto err = options.validate()) throw std::invalid_argument(*err);
  FailureBound b;
  b.failures = failures;
  b.runs = runs;
  b.confidence = options.confidence;
  b.upper = clopper_pearson_upper(failures, runs, options.confidence);
  b.lower = clopper_pearson_lower(failures, runs, options.confidence);
  b.estimate = static_cast<double>(failures) / static_cast<double>(runs);
  return b;
}

}  // namespace quadtune
