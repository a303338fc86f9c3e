#pragma once
// Cuckoo search (Yang & Deb 2009) with the semantics of Yang's reference implementation
// cuckoo_search.m (2009), on the unit cube. docs/optimizers.md#cuckoo-search has the full account.
//
// Initial nests: uniform in [0, 1]^d (nest 0 = x0 when a start point is given); evaluate.
// Each generation:
//  1. Lévy flights, every nest i including the best, per dimension j:
//       x'_ij = clip(x_ij + alpha * step_ij * (x_ij - xbest_j) * z_ij),
//       step_ij = u / |v|^(1/beta) (levy.hpp), z_ij ~ N(0, 1);
//     evaluate the n candidates as one batch; x'_i replaces x_i when f(x'_i) <= f(x_i);
//     update the best.
//  2. Discovery: K_ij = [U(0,1) > pa], one r ~ U(0,1), two random permutations p1, p2:
//       x'_i = clip(x_i + r (x_p1(i) - x_p2(i)) * K_i);
//     evaluate as one batch; replace when <=; update the best.
// So n + 2 n G evaluations after G generations. The best is the first nest of lowest cost.
//
// Random numbers, all from one Rng(seed), in this order: the n x d initial uniforms (nest by
// nest, dimension by dimension; drawn even when nest 0 is x0); then per generation, for
// each nest and dimension u, v (levy_step) and z; then K nest by nest, dimension by
// dimension; r; p1; p2 (each a Fisher-Yates shuffle of 0..n-1: for k = n-1 down to 1 swap
// k with below(k + 1)).
#include <cstdint>
#include <optional>
#include <string>

#include "tuner/optimizers/optimizer.hpp"

namespace quadtune {

namespace schema {
template <class S>
struct Schema;
}

struct CuckooOptions {
  int nests = 15;      ///< n, population (paper: 15)
  double pa = 0.5;     ///< discovery probability: a coordinate moves when U(0,1) > pa
  double beta = 1.5;   ///< Lévy exponent, in (0, 2)
  double alpha = 0.01; ///< Lévy step scale (relative to the distance to the best nest)

  /// "optimizer.<field> = <value>: ..." (cuckoo_options_schema()).
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// Cuckoo search's keys of the [optimizer] table.
[[nodiscard]] const schema::Schema<CuckooOptions>& cuckoo_options_schema();

class CuckooSearch final : public Optimizer {
 public:
  /// Throws std::invalid_argument when the options are invalid.
  CuckooSearch(CuckooOptions options, std::uint64_t seed);

  [[nodiscard]] std::string name() const override { return "csa"; }

  /// Stops only between batches: a batch that would exceed max_evaluations is not started,
  /// so a budget that is not n + 2 n G stops early (and a budget below n throws
  /// std::invalid_argument).
  [[nodiscard]] OptimizerResult minimize(const BatchObjective& objective, int dim,
                                         const std::optional<Eigen::VectorXd>& x0_unit,
                                         const StopCriteria& stop, const RunHooks& hooks) override;

  [[nodiscard]] const CuckooOptions& options() const { return options_; }
  [[nodiscard]] std::uint64_t seed() const { return seed_; }

 private:
  CuckooOptions options_;
  std::uint64_t seed_;
};

}  // namespace quadtune
