#pragma once
// Latin hypercube design in [0, 1)^D (McKay, Beckman & Conover 1979; docs/robust.md#sampling):
// column d holds (pi_d(i) + U_id) / N for a random permutation pi_d of the N strata and
// uniform jitters U_id, so every column has exactly one point in each [k/N, (k+1)/N).
// Column d draws from its own generator, derive_seed(seed, {stream, d}): adding a dimension
// (a new uncertain parameter) leaves the existing columns unchanged.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace quadtune {

struct LatinHypercubeOptions {
  std::string key = "uncertainty";  ///< prefix of validate()'s messages
  std::size_t samples = 8;          ///< N, rows
  std::size_t dimensions = 1;       ///< D, columns
  std::uint64_t seed = 1;

  /// Empty when usable; otherwise "<key>.<field> = <value>: <what is wanted>".
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// Column d of an N-point design from `seed`: the constructor's column d, which depends on
/// (seed, N, d) alone, not on how many columns there are. Any d is allowed, so a caller may
/// give a dimension a fixed column of its own (tuner/robust/uncertainty_set.cpp).
[[nodiscard]] std::vector<double> latin_hypercube_column(std::uint64_t seed, std::size_t samples,
                                                         std::uint64_t d);

class LatinHypercube {
 public:
  /// Throws std::invalid_argument with validate()'s message.
  explicit LatinHypercube(const LatinHypercubeOptions& options);

  [[nodiscard]] std::size_t samples() const { return n_; }
  [[nodiscard]] std::size_t dimensions() const { return d_; }
  /// Point i, coordinate d; in [0, 1), and floor(value * N) is its stratum exactly.
  [[nodiscard]] double operator()(std::size_t i, std::size_t d) const { return x_[i * d_ + d]; }
  /// Point i's D coordinates.
  [[nodiscard]] std::span<const double> row(std::size_t i) const {
    return {x_.data() + i * d_, d_};
  }
  /// Row-major N x D.
  [[nodiscard]] const std::vector<double>& data() const { return x_; }

 private:
  std::size_t n_ = 0, d_ = 0;
  std::vector<double> x_;
};

}  // namespace quadtune
