#pragma once
// What the four Gains structs share: their flat (name, value) form for the tuner and the
// gain-set files and the check that every gain is a finite number >= 0 (messages use
// core/format.hpp, the shortest text that reads back to the same double). Each Gains struct
// describes itself once, in a GainTable (its controller's .cpp), and names(), docs(),
// to_vector(), from_vector() and validate() (GainsBase) are read off that table, so a gain
// cannot be named in one place and forgotten in another.
#include <array>
#include <cmath>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "core/format.hpp"

namespace quadtune {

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
class GainTable {
 public:
  /// `prefix` ("pc") starts every message.
  constexpr GainTable(std::string_view prefix, const std::array<GainField<Gains, Vec>, N>& fields)
      : prefix_(prefix), fields_(fields) {
    for (std::size_t i = 0; i < N; ++i) {
      names_[i] = fields[i].name;
      docs_[i] = fields[i].doc;
    }
  }

  constexpr const std::array<std::string_view, N>& names() const { return names_; }
  constexpr const std::array<std::string_view, N>& docs() const { return docs_; }

  /// Every component of every member named exactly once; with sizeof(Gains) == N doubles
  /// (checked next to each table) no component is left out either.
  constexpr bool covers_each_component_once() const {
    for (std::size_t i = 0; i < N; ++i) {
      if (fields_[i].index < 0 || fields_[i].index >= Vec::SizeAtCompileTime) return false;
      for (std::size_t j = 0; j < i; ++j)
        if (fields_[j].member == fields_[i].member && fields_[j].index == fields_[i].index)
          return false;
    }
    return true;
  }

  double get(const Gains& g, std::size_t i) const {
    return (g.*(fields_[i].member))[fields_[i].index];
  }

  Eigen::VectorXd to_vector(const Gains& g) const {
    Eigen::VectorXd v(static_cast<Eigen::Index>(N));
    for (std::size_t i = 0; i < N; ++i) v[static_cast<Eigen::Index>(i)] = get(g, i);
    return v;
  }

  /// Throws std::invalid_argument when v.size() != N.
  Gains from_vector(const Eigen::VectorXd& v) const {
    require_gain_count(prefix_, N, v);
    Gains g;
    for (std::size_t i = 0; i < N; ++i)
      (g.*(fields_[i].member))[fields_[i].index] = v[static_cast<Eigen::Index>(i)];
    return g;
  }

  /// "<prefix>.<name> = <value>: must be a finite number >= 0" for the first bad gain.
  std::optional<std::string> validate(const Gains& g) const {
    for (std::size_t i = 0; i < N; ++i) {
      const double x = get(g, i);
      if (!(std::isfinite(x) && x >= 0.0))
        return std::string(prefix_) + "." + std::string(fields_[i].name) + " = " +
               format_number(x) + ": must be a finite number >= 0";
    }
    return std::nullopt;
  }

 private:
  std::string_view prefix_;
  std::array<GainField<Gains, Vec>, N> fields_;
  std::array<std::string_view, N> names_{};
  std::array<std::string_view, N> docs_{};
};

/// The argument by which GainsBase finds a Gains struct's table: each controller header
/// declares `const GainTable<G, ...>& gain_table(GainsTag<G>)` for its G = XxGainsOf<double>
/// and its .cpp defines it, so argument-dependent lookup finds the one of each struct.
template <class Gains>
struct GainsTag {};

/// What every Gains struct offers besides its members, read off its table. A Gains struct
/// derives from GainsBase<itself, N>: an empty base, so the members keep their offsets and the
/// struct stays N numbers in a row (the lane kernels copy it member by member). Only the
/// struct of doubles has a table; on a struct of lanes (W candidates' gains side by side) only
/// `size` and paper() exist, and a call of the others does not compile.
template <class Gains, std::size_t N>
struct GainsBase {
  static constexpr std::size_t size = N;

  /// The gain names (the gain-set keys) in the order of to_vector().
  static const std::array<std::string_view, N>& names() { return table().names(); }
  /// What each gain is, with its unit; same order.
  static const std::array<std::string_view, N>& docs() { return table().docs(); }
  /// The paper's tuned gains: the members' defaults.
  static Gains paper() { return Gains{}; }

  Eigen::VectorXd to_vector() const { return table().to_vector(self()); }
  /// Throws std::invalid_argument when v.size() != size.
  static Gains from_vector(const Eigen::VectorXd& v) { return table().from_vector(v); }
  /// "pc.kp_x = -1: must be a finite number >= 0" for the first bad gain, or nullopt.
  [[nodiscard]] std::optional<std::string> validate() const { return table().validate(self()); }

 private:
  static const auto& table() { return gain_table(GainsTag<Gains>{}); }
  const Gains& self() const { return static_cast<const Gains&>(*this); }
};

/// Throws std::invalid_argument with the message of a failed validate().
inline void throw_if_invalid(const std::optional<std::string>& error) {
  if (error) throw std::invalid_argument(*error);
}

}  // namespace quadtune
