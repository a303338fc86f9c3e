#pragma once
// `algorithm = "auto"`: a budget- and dimension-aware portfolio of two methods quadtune already
// has, run one after the other on one budget (docs/optimizers.md#auto).
//
//   phase 1, local:   LN_SBPLX from the start point (tuning: the base gains), for
//                     B1 = min(B, max(local_per_dim * (n + 1), local_share * B)) evaluations
//                     (with the default local_share = 1: the whole budget B), or until it
//                     converges (xtol_rel = local_xtol_rel) or stagnates;
//   phase 2, global:  BIPOP-CMA-ES from the best point phase 1 found, with step
//                     refine_sigma, for whatever phase 1 left: B - B1, plus what it saved by
//                     ending early (skipped when that is less than one CMA-ES generation).
//
// Why this shape (docs/optimizers.md#auto, bench/results/optimizers-suite-interim.md): on the
// paper's problems the base gains are a good start, and Subplex from them is the best or within
// 0.02 W of the best method at 300 evaluations on every problem, where population methods
// spend their budget exploring. A first rule gave Subplex half of a large budget and CMA-ES
// the other half: on five of six problem-budget blocks at 1500 and 6000 the CMA-ES half found
// nothing below where Subplex had stopped, while Subplex with the whole budget went lower. So
// Subplex keeps the budget while it makes progress, and CMA-ES, with BIPOP's restarts from
// uniform points, searches elsewhere with what a converged Subplex leaves.
//
// Budgets: max_evaluations splits as above; without it (a wall clock or a generation count)
// phase 1 runs until it converges or uses local_per_dim * (n + 1) evaluations and phase 2
// gets the rest (the local phase is serial, CMA-ES evaluates in parallel: under a clock, time
// favours it). Generations count on from phase to phase (a local "generation" is one
// history record of NloptOptions::record_every evaluations, a CMA-ES one a population), and
// max_generations, the target cost, the wall clock and should_stop end the whole run;
// stagnation ends a phase (so a stalled local phase hands over to CMA-ES).
//
// Determinism: phase 1 is deterministic, phase 2 draws from Rng(seed); the points asked are a
// function of the seed and the costs told, so runs are identical at any thread count and
// resume by replay like every optimizer (tuner/evaluation/checkpoint.hpp).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tuner/optimizers/optimizer.hpp"

namespace quadtune {

struct AutoOptions {
  std::string local_algorithm = "LN_SBPLX";
  int local_per_dim = 20;       ///< phase 1 gets at least this many evaluations per (n + 1)
  double local_share = 1.0;     ///< ... and at least this share of a larger budget
  double local_xtol_rel = 1e-6; ///< phase 1 ends when its steps are this small
  double refine_sigma = 0.1;    ///< CMA-ES's first step, unit-cube coordinates

  [[nodiscard]] std::optional<std::string> validate() const;
};

struct AutoPhase {
  std::string algorithm;  ///< "LN_SBPLX", "cmaes"
  long evaluations = 0;   ///< its cap; 0 = until it ends by itself or the clock (wall budgets)
};

/// The phases auto plans for dimension n and evaluation budget B (0 = wall clock only): always
/// the local phase, then CMA-ES. Phase 2's cap is what phase 1 leaves; the plan shows it as
/// B - B1 (0 when phase 1 may use the whole budget: then CMA-ES runs only if it ends early).
[[nodiscard]] std::vector<AutoPhase> auto_plan(const AutoOptions& options, int dim, long budget);

class AutoSearch final : public Optimizer {
 public:
  /// Throws std::invalid_argument when the options are invalid.
  AutoSearch(AutoOptions options, std::uint64_t seed);

  [[nodiscard]] std::string name() const override { return "auto"; }
  [[nodiscard]] OptimizerResult minimize(const BatchObjective& objective, int dim,
                                         const std::optional<Eigen::VectorXd>& x0_unit,
                                         const StopCriteria& stop, const RunHooks& hooks) override;

  /// The phases the last minimize() ran, with the evaluations each used.
  [[nodiscard]] const std::vector<AutoPhase>& phases_run() const { return phases_run_; }

 private:
  AutoOptions options_;
  std::uint64_t seed_;
  std::vector<AutoPhase> phases_run_;
};

}  // namespace quadtune
