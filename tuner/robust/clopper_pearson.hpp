#pragma once
// Exact (Clopper–Pearson 1934) confidence bounds for a binomial failure probability from k
// failures in n runs (docs/robust.md#failure-probability). The one-sided upper bound at
// confidence c is the p_U with
//
//   P(X <= k | n, p_U) = 1 - c,    i.e.  p_U = the c-quantile of Beta(k + 1, n - k),
//
// found by bisection on the binomial CDF (monotone decreasing in p), which is evaluated as
// the regularised incomplete beta I_{1-p}(n - k, k + 1). k = 0 gives 1 - (1 - c)^(1/n).
// The bound is conservative: it covers the true p with probability >= c for every p and n.
#include <cstdint>
#include <optional>
#include <string>

namespace quadtune {

struct ClopperPearsonOptions {
  std::string key = "validation";  ///< prefix of validate()'s messages
  double confidence = 0.95;        ///< one-sided level, in (0, 1)

  /// Empty when usable; otherwise "<key>.confidence = <value>: must be in (0, 1)".
  [[nodiscard]] std::optional<std::string> validate() const;
};

struct FailureBound {
  std::uint64_t failures = 0;
  std::uint64_t runs = 0;
  double confidence = 0.95;
  double estimate = 0.0;  ///< k / n
  double lower = 0.0;     ///< one-sided lower bound at `confidence` (0 when k = 0)
  double upper = 1.0;     ///< one-sided upper bound at `confidence` (1 when k = n)
};

/// Throws std::invalid_argument when runs == 0, failures > runs or the options are invalid.
[[nodiscard]] FailureBound failure_bound(std::uint64_t failures, std::uint64_t runs,
                                         const ClopperPearsonOptions& options = {});
[[nodiscard]] double clopper_pearson_upper(std::uint64_t failures, std::uint64_t runs,
                                           double confidence = 0.95);
[[nodiscard]] double clopper_pearson_lower(std::uint64_t failures, std::uint64_t runs,
                                           double confidence = 0.95);

/// P(X <= k) for X ~ Binomial(n, p).
[[nodiscard]] double binomial_cdf(std::uint64_t k, std::uint64_t n, double p);
/// I_x(a, b), a, b > 0, x in [0, 1]: Lentz's continued fraction (Numerical Recipes §6.4),
/// on the side of the symmetry I_x(a, b) = 1 - I_{1-x}(b, a) where it converges fast.
[[nodiscard]] double regularized_incomplete_beta(double a, double b, double x);

}  // namespace quadtune
