#pragma once
// The box the tuner searches, and its map to the unit cube the optimizers work on.
//
//   linear:  p = lower + u (upper - lower)
//   log:     p = lower (upper / lower)^u          (needs lower > 0)
//
// so u = 0 gives lower and u = 1 gives upper exactly. The default space
// (docs/optimizers.md#search-space) is log-scaled [g0 / 10, 10 g0] around a base gain set g0: equal
// unit steps are equal factors, which suits gains that may be off by an order of magnitude.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/enum_table.hpp"

namespace quadtune {

enum class Scale { Linear, Log };

/// "linear" / "log".
[[nodiscard]] const char* scale_name(Scale scale);
/// The names of Scale (core/enum_table.hpp: ASCII case ignored).
[[nodiscard]] const EnumTable<Scale>& scale_table();

struct SearchSpace {
  std::vector<std::string> names;  ///< one per dimension, unique (e.g. "kp_x")
  Eigen::VectorXd lower;           ///< in parameter units
  Eigen::VectorXd upper;
  std::vector<Scale> scales;

  /// [g0 / factor, factor g0] per dimension (sorted, so a negative g0 gives a valid linear
  /// interval); every dimension log-scaled when `log`, else linear. Throws
  /// std::invalid_argument when names and base differ in size or factor <= 1; the bounds
  /// themselves are checked by validate() (a log space around g0 <= 0 is invalid).
  [[nodiscard]] static SearchSpace around(const std::vector<std::string>& names,
                                          const Eigen::VectorXd& base, double factor = 10.0,
                                          bool log = true);

  [[nodiscard]] int dim() const { return static_cast<int>(names.size()); }

  /// Unit cube -> parameters. `unit` is not clipped: values outside [0, 1] extrapolate.
  [[nodiscard]] Eigen::VectorXd to_params(const Eigen::VectorXd& unit) const;
  /// Parameters -> unit cube (inverse of to_params; outside the bounds gives outside [0, 1]).
  [[nodiscard]] Eigen::VectorXd to_unit(const Eigen::VectorXd& params) const;

  /// Sizes agree, names non-empty and unique, bounds finite with lower < upper, and
  /// lower > 0 on a log scale. Messages name the dimension: "bounds.kp_x: lower 3 > upper 2".
  [[nodiscard]] std::optional<std::string> validate() const;
};

}  // namespace quadtune
