#pragma once
// What the four Gains structs share: their flat (name, value) form for the tuner and the
// gain-set files and the check that every gain is a finite number >= 0 (messages use
// core/format.hpp).
#include <array>
#include <cmath>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "core/controller.hpp"
#include "core/format.hpp"

namespace quadtune {

/// "<prefix>.<name> = <value>: must be a finite number >= 0" for the first bad gain.
template <std::size_t N>
std::optional<std::string> check_gain_vector(std::string_view prefix,
                                             const std::array<std::string_view, N>& names,
                                             const Eigen::VectorXd& v) {
  for (std::size_t i = 0; i < N; ++i) {
    const double x = v[static_cast<Eigen::Index>(i)];
    if (!(std::isfinite(x) && x >= 0.0))
      return std::string(prefix) + "." + std::string(names[i]) + " = " + format_number(x) +
             ": must be a finite number >= 0";
  }
  return std::nullopt;
}

/// Throws std::invalid_argument unless `v` has one entry per name.
inline void require_gain_count(std::string_view prefix, std::size_t n, const Eigen::VectorXd& v) {
  if (static_cast<std::size_t>(v.size()) != n)
    throw std::invalid_argument(std::string(prefix) + " gains: expected " + std::to_string(n) +
                                " values, got " + std::to_string(v.size()));
}

}  // namespace quadtune

namespace quadtune {

/// Throws std::invalid_argument with the message of a failed validate().
inline void throw_if_invalid(const std::optional<std::string>& error) {
  if (error) throw std::invalid_argument(*error);
}

/// What every controller's constructor checks: its gains, then the shared options and the
/// nominal model it believes in.
inline void check_controller_inputs(const std::optional<std::string>& gains_error,
                                    const ControllerContext& context) {
  throw_if_invalid(gains_error);
  throw_if_invalid(context.options.validate());
  throw_if_invalid(context.nominal.validate());
}

}  // namespace quadtune
