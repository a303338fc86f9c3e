#pragma once
// One uncertain parameter's distribution (docs/robust.md#distributions): uniform, truncated
// normal, or an equally likely list of values, each relative to the nominal value or absolute.
// sample(u) is the inverse CDF, so a Latin hypercube (or any design in [0, 1)) maps through it
// stratum by stratum and a draw is a pure function of u.
//
//   uniform  relative: nominal (1 + fraction (2u - 1))     absolute: lo + u (hi - lo)
//   normal   mean = nominal, sd (relative: sd |nominal|), truncated at mean +- k sd:
//            x = mean + sd Phi^-1(Phi(-k) + u (Phi(k) - Phi(-k)))
//   list     values[floor(u n)] (relative: nominal * values[...])
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/enum_table.hpp"

namespace quadtune {

enum class DistributionKind { Uniform, Normal, List };

/// `dist = "uniform"`, `"normal"`, `"list"`: the names a job file writes.
[[nodiscard]] const EnumTable<DistributionKind>& distribution_kind_table();
/// "uniform" / "normal" / "list".
[[nodiscard]] const char* distribution_kind_name(DistributionKind kind);

/// One key of a distribution's inline table (`m = { dist = "normal", rel_sd = 0.05 }`) and the
/// kind that reads it; `dist` is every kind's. The job reader's unknown-key message and the
/// docs/jobs.md table come from this one list.
struct DistributionKey {
  std::string_view key;
  std::optional<DistributionKind> kind;  ///< nullopt: every kind
  std::string_view doc;
};
[[nodiscard]] std::span<const DistributionKey> distribution_keys();
/// "dist, rel, range": the keys `kind` reads, in the table's order.
[[nodiscard]] std::string distribution_key_list(DistributionKind kind);

struct DistributionOptions {
  std::string key = "uncertainty.param";  ///< prefix of validate()'s messages
  DistributionKind kind = DistributionKind::Uniform;
  bool relative = true;       ///< fraction, sd and values are relative to the nominal
  double nominal = 1.0;       ///< the model's value (normal: the mean)
  double fraction = 0.1;      ///< uniform, relative: nominal (1 +- fraction)
  double lo = 0.0;            ///< uniform, absolute
  double hi = 1.0;            ///< uniform, absolute
  double sd = 0.1;            ///< normal: standard deviation (relative: a fraction of |nominal|)
  double truncation = 3.0;    ///< normal: k, the support is mean +- k sd
  std::vector<double> values; ///< list, equally likely (relative: multipliers of the nominal)
  /// Mass-like parameter: every value of the support must be > 0 (a relative fraction must be
  /// < 1, a truncated normal must end above 0).
  bool positive = false;

  /// Empty when usable; otherwise "<key>.<field> = <value>: <what is wanted>".
  [[nodiscard]] std::optional<std::string> validate() const;
};

class Distribution {
 public:
  /// Throws std::invalid_argument with validate()'s message.
  explicit Distribution(DistributionOptions options);

  /// Inverse CDF at u in [0, 1); u outside is clamped, so every result is in the support.
  [[nodiscard]] double sample(double u) const;
  [[nodiscard]] double lower() const { return lower_; }  ///< smallest value of the support
  [[nodiscard]] double upper() const { return upper_; }  ///< largest value of the support
  [[nodiscard]] const DistributionOptions& options() const { return options_; }
  /// For reports, e.g. "normal(mean 0.285, sd 0.01425, truncated at 3 sd)".
  [[nodiscard]] std::string describe() const;

 private:
  DistributionOptions options_;
  double lower_ = 0.0, upper_ = 0.0;
  double mean_ = 0.0, sd_ = 0.0;      // normal, absolute
  double tail_ = 0.0, mass_ = 0.0;    // normal: Phi(-k) and Phi(k) - Phi(-k)
};

/// Standard normal CDF and its inverse (Acklam's rational approximation polished by one
/// Halley step against erfc: relative error near 1e-15 on (0, 1)).
[[nodiscard]] double normal_cdf(double x);
[[nodiscard]] double normal_quantile(double p);

}  // namespace quadtune
