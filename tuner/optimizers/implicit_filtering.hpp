#pragma once
// Implicit filtering (Kelley, "Implicit Filtering", SIAM 2011; Gilmore & Kelley 1995) on
// blocks of coordinates: a local method that asks for its points in batches. Around the centre
// x it evaluates a stencil x +- h_i e_i over one block of `block` coordinates at once, takes
// from it a central-difference slope and, since the three points of each coordinate fix a
// parabola, a curvature per coordinate; then it tries `line_points` steps along the resulting
// diagonal-Newton step and three along it plus its last move (pattern moves), also at once,
// and moves to the best point evaluated. A coordinate whose two stencil points both fail to
// beat the centre has its scale h_i halved: the method sees the objective at the scale h_i,
// which filters out ripples below it (the run's cost is piecewise smooth: samples, switches,
// saturations). The blocks are taken in turn, as Subplex (Rowan 1990) takes its subspaces.
//
// Why it is auto's batched local phase (docs/optimizers.md#auto, bench/results/auto-batch/,
// bench/results/optimizers-suite/): Subplex, the best local method per evaluation on the
// paper's problems, asks for one point at a time; this method asks for 2 block points (8 for
// blocks of 4: one batch of SIMD lanes), then line_points + 3, and its steps along coordinates
// suit gains that act mostly on their own axes. Measured on the paper's eight nominal
// problems (2026-12-25): the whole stencil (block = 0, 2n points, one scale halved for all,
// four line points) left a median gap of 24 mW at 300 evaluations; blocks of 4 with one scale
// per coordinate and two line points 9 mW, and 0.7 mW against 3.2 at 1,500. Blocks of 3 and
// 5, blocks of consecutive coordinates, and a block halving its scales together were worse;
// earlier, a small-step CMA-ES (population 8 or 16) was worse per evaluation over the first
// few hundred evaluations, a BFGS model (Kelley's quasi-Newton form) worse by 0.4 W on MC
// p2p-T, and without the pattern moves the method stalled on WC p2p-T.
//
// One iteration, in the unit cube, centre x with cost f, scales h_i (all `scale` at first):
//   block    the next block of the coordinates' order, cut into blocks of `block` (0: all of
//            them, one block). The first order takes every B-th coordinate together (B the
//            number of blocks: a gain vector lists one kind of gain for each axis in a row, so
//            a block mixes kinds and axes); after each cycle through the blocks the order is
//            sorted by how far each coordinate moved in that cycle, largest first (stable),
//            Subplex's rule that the coordinates that are moving go together. A block whose
//            scales are all below min_scale is passed over.
//   stencil  for each i of the block, offsets a_i < 0 < b_i: -h_i and +h_i, or, at a face, the
//            two points at h_i and 2h_i inside (one-sided); costs f_a, f_b (one batch)
//   model    the parabola through (a, f_a), (0, f), (b, f_b) has slope g_i and curvature c_i
//            at 0; step s_i = -g_i / max(c_i, |g_i| / 2h_i): Newton's step within 2h_i, the
//            reach the stencil's model is trusted to (a flat or concave coordinate moves 2h_i
//            along its slope); a coordinate whose stencil has a diverged (infinite) cost moves
//            to its better finite point if that beats f; coordinates outside the block: 0
//   line     points clip(x + t_k s), t_k = 1, 1/2, 1/4, ... (line_points of them), and after
//            the first move m = x - x_prev the pattern points clip(x + s + k m), k = 1, 2, 4
//            (Hooke & Jeeves's pattern move), all in one batch
//   move     to the best point of both batches if it beats f (ties: the earlier point);
//            each coordinate of the block whose f_a and f_b are both >= f: h_i <- h_i / 2
// The run ends (Converged) when every h_i < min_scale. A batch that would exceed
// max_evaluations is cut to what is left, so the whole budget is used.
//
// Determinism: no random numbers; the points asked are a function of the start and the costs.
#include <optional>
#include <string>

#include "tuner/optimizers/optimizer.hpp"

namespace quadtune {

namespace schema {
template <class S>
struct Schema;
}

struct ImplicitFilteringOptions {
  double scale = 0.1;        ///< first stencil scale h_i, unit-cube coordinates, in (0, 0.5]
  double min_scale = 1e-6;   ///< the run ends when every h_i falls below this (> 0)
  int line_points = 2;       ///< steps tried along the model step per iteration (t = 1, 1/2, ...)
  int batch = 0;             ///< points per objective call: 0 = a whole stencil; N: at most N (same points)
  int block = 4;             ///< coordinates per stencil, in turn; 0 = all of them at once

  /// "implicit_filtering.<field> = <value>: ..." (implicit_filtering_options_schema()).
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// The options' rules. Implicit filtering has no job-file table of its own: auto builds its
/// options (scale from `[optimizer] local_scale`, batch from `batch`), and this schema is what
/// both auto's check and the constructor hold them to.
[[nodiscard]] const schema::Schema<ImplicitFilteringOptions>& implicit_filtering_options_schema();

class ImplicitFiltering final : public Optimizer {
 public:
  /// Throws std::invalid_argument when the options are invalid.
  explicit ImplicitFiltering(ImplicitFilteringOptions options);

  [[nodiscard]] std::string name() const override { return "implicit-filtering"; }
  [[nodiscard]] OptimizerResult minimize(const BatchObjective& objective, int dim,
                                         const std::optional<Eigen::VectorXd>& x0_unit,
                                         const StopCriteria& stop, const RunHooks& hooks) override;

 private:
  ImplicitFilteringOptions options_;
};

}  // namespace quadtune
