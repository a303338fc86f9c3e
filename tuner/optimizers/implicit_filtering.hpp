#pragma once
// Implicit filtering (Kelley, "Implicit Filtering", SIAM 2011; Gilmore & Kelley 1995): a local
// method that asks for its points in batches. Around the centre x it evaluates a stencil of
// 2n points x +- h e_i at once, takes from it a central-difference gradient and, since the
// three points of each coordinate fix a parabola, a curvature per coordinate; then it tries
// `line_points` steps along the resulting diagonal-Newton step and three along it plus its
// last move (pattern moves), also at once, and moves to the best point evaluated. When no
// stencil point beats the centre (a "stencil failure") the scale h is halved: the method sees the objective at the scale h, which filters out
// ripples below it (the run's cost is piecewise smooth: samples, switches, saturations).
//
// Why it is auto's batched local phase (docs/optimizers.md#auto, bench/results/auto-batch/):
// Subplex, the best local method per evaluation on the paper's problems, asks for one point
// at a time; this method asks for 2n, then line_points + 3, and its steps along coordinates
// suit gains that act mostly on their own axes. Measured on the paper's problems: over the
// first few hundred evaluations a small-step CMA-ES (population 8 or 16) was worse per
// evaluation (by 1,500 it overtakes, so auto hands over to it), and this method with a BFGS
// model (Kelley's quasi-Newton form) worse by 0.4 W on MC p2p-T; without the pattern moves it
// stalled on WC p2p-T (0.14 W behind at 1,500 evaluations).
//
// One iteration, in the unit cube, centre x with cost f, scale h:
//   stencil  for each i, offsets a_i < 0 < b_i: -h and +h, or, at a face, the two points at
//            h and 2h inside (one-sided); costs f_a, f_b (one batch of 2n points)
//   model    the parabola through (a, f_a), (0, f), (b, f_b) has slope g_i and curvature c_i
//            at 0; step s_i = -g_i / max(c_i, |g_i| / 2h): Newton's step within 2h, the reach
//            the stencil's model is trusted to (a flat or concave coordinate moves 2h along its
//            slope); a coordinate whose stencil has a diverged (infinite) cost moves to its
//            better finite point if that beats f
//   line     points clip(x + t_k s), t_k = 1, 1/2, 1/4, ... (line_points of them), and after
//            the first move m = x - x_prev the pattern points clip(x + s + k m), k = 1, 2, 4
//            (Hooke & Jeeves's pattern move), all in one batch
//   move     to the best point of both batches if it beats f (ties: the earlier point);
//            if no stencil point beat f, h <- h / 2
// The run ends (Converged) when h < min_scale. A batch that would exceed max_evaluations is
// cut to what is left, so the whole budget is used.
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
  double scale = 0.1;        ///< first stencil scale h, unit-cube coordinates, in (0, 0.5]
  double min_scale = 1e-6;   ///< the run ends when h falls below this (> 0)
  int line_points = 4;       ///< steps tried along the model step per iteration (t = 1, 1/2, ...)
  int batch = 0;             ///< points per objective call: 0 = a whole stencil; N: at most N (same points)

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
