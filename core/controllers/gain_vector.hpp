#pragma once
// What the four Gains structs share: their flat (name, value) form for the tuner and the
// gain-set files, the check that every gain is a finite number >= 0, and the number format
// used in messages (shortest text that reads back to the same double). Each Gains struct
// describes itself once, in a GainTable (its .cpp), and names(), to_vector(), from_vector()
// and validate() are read off that table, so a gain cannot be named in one place and
// forgotten in another.
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "core/controller.hpp"

namespace quadtune {

/// Shortest decimal text that parses back to `v` ("-1", "0.0926", "nan", "inf").
inline std::string format_number(double v) {
  std::array<char, 64> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), res.ptr);
}

/// Throws std::invalid_argument unless `v` has one entry per name.
inline void require_gain_count(std::string_view prefix, std::size_t n, const Eigen::VectorXd& v) {
  if (static_cast<std::size_t>(v.size()) != n)
    throw std::invalid_argument(std::string(prefix) + " gains: expected " + std::to_string(n) +
                                " values, got " + std::to_string(v.size()));
}

/// One gain: its name (the gain-set key), where it lives in the Gains struct and what it is.
template <class Gains, class Vec>
struct GainField {
  std::string_view name;
  Vec Gains::*member;
  int index;             ///< component of `member`
  std::string_view doc;  ///< meaning and unit
};

/// A Gains struct's gains in the order of its flat vector.
template <class Gains, class Vec, std::size_t N>
struct GainTable {
  std::string_view prefix;  ///< "pc": starts every message
  std::array<GainField<Gains, Vec>, N> fields;

  constexpr std::array<std::string_view, N> names() const {
    std::array<std::string_view, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = fields[i].name;
    return out;
  }

  constexpr std::array<std::string_view, N> docs() const {
    std::array<std::string_view, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = fields[i].doc;
    return out;
  }

  /// Every component of every member named exactly once; with sizeof(Gains) == N doubles
  /// (checked next to each table) no component is left out either.
  constexpr bool covers_each_component_once() const {
    for (std::size_t i = 0; i < N; ++i) {
      if (fields[i].index < 0 || fields[i].index >= Vec::SizeAtCompileTime) return false;
      for (std::size_t j = 0; j < i; ++j)
        if (fields[j].member == fields[i].member && fields[j].index == fields[i].index)
          return false;
    }
    return true;
  }

  double get(const Gains& g, std::size_t i) const {
    return (g.*(fields[i].member))[fields[i].index];
  }

  Eigen::VectorXd to_vector(const Gains& g) const {
    Eigen::VectorXd v(static_cast<Eigen::Index>(N));
    for (std::size_t i = 0; i < N; ++i) v[static_cast<Eigen::Index>(i)] = get(g, i);
    return v;
  }

  /// Throws std::invalid_argument when v.size() != N.
  Gains from_vector(const Eigen::VectorXd& v) const {
    require_gain_count(prefix, N, v);
    Gains g;
    for (std::size_t i = 0; i < N; ++i)
      (g.*(fields[i].member))[fields[i].index] = v[static_cast<Eigen::Index>(i)];
    return g;
  }

  /// "<prefix>.<name> = <value>: must be a finite number >= 0" for the first bad gain.
  std::optional<std::string> validate(const Gains& g) const {
    for (std::size_t i = 0; i < N; ++i) {
      const double x = get(g, i);
      if (!(std::isfinite(x) && x >= 0.0))
        return std::string(prefix) + "." + std::string(fields[i].name) + " = " +
               format_number(x) + ": must be a finite number >= 0";
    }
    return std::nullopt;
  }
};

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
