#pragma once
// `algorithm = "auto"`: a budget- and dimension-aware portfolio of methods quadtune already
// has, run one after the other on one budget (docs/optimizers.md#auto).
//
// With `batch = 1` (serial; the default for an objective of 8 cases or more):
//   phase 1, local:   LN_SBPLX from the start point (tuning: the base gains), one point at a
//                     time, for B1 = min(B, max(local_per_dim * (n + 1), local_share * B))
//                     evaluations (the default local_share = 1: the whole budget B), or until
//                     it converges or stagnates;
//   phase 2, global:  BIPOP-CMA-ES from phase 1's best, step refine_sigma, for what phase 1
//                     left (skipped when that is less than one CMA-ES generation).
// Batched (`batch = 0` or N >= 2; the default for fewer than 8 cases per evaluation):
//   phase 1, local:   implicit filtering (implicit_filtering.hpp) from the start point, on
//                     blocks of local_block coordinates, each block's stencil of 2 local_block
//                     points asked at once, for B1 = min(B, local_per_dim (n + 1));
//   phase 2, polish:  one CMA-ES run without restarts from phase 1's best, step polish_sigma,
//                     populations of polish_lambda (one batch of lanes), for the rest;
//   phase 3, global:  BIPOP-CMA-ES, step refine_sigma, for what a converged polish leaves.
// global_start = "base" (not the default) starts the global phase of either plan at the start
// point instead, with CMA-ES's own first step (CmaesOptions::sigma0): a second search that does
// not follow phase 1 into its basin; and the polish then also ends when it stalls (its best
// lowered by less than kAutoPolishStallTolerance of itself in kAutoPolishStallGenerations
// generations), so that a polish creeping along a basin's floor leaves the rest to it. Why:
// on pc-helix implicit filtering settles 35 mW above the best cost any method finds, and the
// polish spends all of 6,000 evaluations there; a larger polish step or a stalled polish handing
// over to BIPOP from its point did not leave the basin, a second CMA-ES run from the base gains
// did (0.53 mW above it, 3 seeds;
// docs/optimizers.md#a-second-start-from-the-base-gains).
//
// Why this shape (docs/optimizers.md#auto, bench/results/optimizers-suite/,
// bench/results/auto-batch/): on the paper's problems the base gains are a good start, and a
// local method from them beats population methods that spend their budget exploring. Subplex is
// the best such method per evaluation, but it asks for one point at a time: when a point is one
// simulation it takes the scalar path on one thread, and at equal wall time it lost to CMA-ES's
// batches in lanes. Implicit filtering is the best batched method over the first few hundred
// evaluations; from there a small-step CMA-ES overtakes it. When a point is already eight or
// more simulations (a robust job's draws) it fills the lanes alone, and Subplex's better steps
// are worth more than the threads a batch would add. The rule reads the job, never the thread
// or rank count, so the points asked, and the result, are the same at any count.
//
// Budgets: only phase 1 is held to its plan; each later phase may use all that is left.
// Without max_evaluations (a wall clock or a generation count) phase 1 runs until it converges
// or uses local_per_dim * (n + 1) evaluations and the later phases get the rest. Generations
// count on from phase to phase (a Subplex "generation" is one history record of
// NloptOptions::record_every evaluations, an implicit-filtering one a stencil and its line, a
// CMA-ES one a population), and max_generations, the target cost, the wall clock and
// should_stop end the whole run; stagnation ends a phase.
//
// Determinism: both local methods are deterministic; CMA-ES draws from Rng(seed); the points
// asked are a function of the seed and the costs told, so runs are identical at any thread
// count and resume by replay like every optimizer (tuner/evaluation/checkpoint.hpp).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/enum_table.hpp"
#include "tuner/optimizers/optimizer.hpp"

namespace quadtune {

namespace schema {
template <class S>
struct Schema;
}

/// `batch = -1`, the default: chosen by the objective's cases per evaluation
/// (resolve_auto_batch). Without that count (a test function), it is 0.
inline constexpr int kAutoBatchByCases = -1;
/// The cases of one evaluation that fill a batch of SIMD lanes by themselves
/// (core/simd/lane_batch.hpp's kLaneWidth; tuner/jobs checks that the two agree).
inline constexpr std::size_t kAutoFullLaneCases = 8;

/// Where auto's global phase (BIPOP-CMA-ES) begins.
enum class AutoGlobalStart {
  Best,  ///< the best point so far, step refine_sigma: a wider look around what phase 1 found
  Base,  ///< the start point (the base gains), CMA-ES's own step: a second, independent search
};
[[nodiscard]] const EnumTable<AutoGlobalStart>& auto_global_start_table();

/// global_start = "base": the polish ends when, for this many generations (of polish_lambda
/// points: 480 evaluations), its best has not been lowered by more than this fraction of itself.
inline constexpr long kAutoPolishStallGenerations = 60;
inline constexpr double kAutoPolishStallTolerance = 1e-7;

struct AutoOptions {
  /// The local phase's batches: 0 implicit filtering, each stencil (2 local_block points)
  /// asked at once; N >= 2 the same method, its stencils asked N points at a time (the same points and
  /// result, less parallelism); 1 local_algorithm (Subplex), one point at a time; -1 (the
  /// default) by the cases per evaluation, resolve_auto_batch.
  int batch = kAutoBatchByCases;
  double local_scale = 0.1;  ///< implicit filtering's first stencil scale, unit-cube coordinates
  int local_block = 4;       ///< implicit filtering's coordinates per stencil (0 = all n at once)
  std::string local_algorithm = "LN_SBPLX";  ///< the serial local phase (batch = 1)
  int local_per_dim = 20;       ///< phase 1 gets at least this many evaluations per (n + 1)
  double local_share = 1.0;     ///< ... and at least this share of a larger budget
  double local_xtol_rel = 1e-6; ///< phase 1 ends when its steps are this small
  double refine_sigma = 0.1;    ///< BIPOP-CMA-ES's first step, unit-cube coordinates
  /// The batched plan's polish: a CMA-ES run without restarts from implicit filtering's best,
  /// with this first step and population (one batch of SIMD lanes, kLaneWidth).
  double polish_sigma = 0.05;
  int polish_lambda = 8;
  /// "best" (the default): the global phase from the best point so far; "base": from the start
  /// point with CMA-ES's own step, after a polish that ends when it stalls (see the top).
  AutoGlobalStart global_start = AutoGlobalStart::Best;

  [[nodiscard]] std::optional<std::string> validate() const;
};

/// `batch = -1` made concrete for an objective of `cases_per_evaluation` cases: 1 (Subplex)
/// when they fill a batch of lanes by themselves (at least kAutoFullLaneCases: a robust job's
/// draws), else 0 (implicit filtering's stencils). Why (docs/optimizers.md#auto): a point
/// that fills the lanes alone gains from a batch only the threads and ranks, and on such
/// jobs Subplex's steps are worth more than that (the default job: 63.43 against 64.23 W at
/// 600 evaluations). A property of the job, not of the machine: the result is the same at
/// any thread, lane or rank count. Another batch is returned as it is.
[[nodiscard]] AutoOptions resolve_auto_batch(AutoOptions options, std::size_t cases_per_evaluation);

/// auto's keys of the [optimizer] table (batch, local_scale, local_block, global_start); the other
/// fields are fixed rules.
[[nodiscard]] const schema::Schema<AutoOptions>& auto_options_schema();

struct AutoPhase {
  std::string algorithm;  ///< "LN_SBPLX", "implicit-filtering", "cmaes"
  long evaluations = 0;   ///< planned (phase 1: its cap; later: what phase 1 leaves); 0 = until it
                          ///< ends by itself or the clock (wall budgets)
  long batch = 1;         ///< points asked at once (the first CMA-ES run's population)
  bool local = false;     ///< phase 1 (from the start point)
  double sigma0 = 0.0;    ///< CMA-ES: its first step (unit cube)
  bool restarts = true;   ///< CMA-ES: BIPOP restarts (the global phase), or one run (the polish)
  bool from_start = false;      ///< begins at the start point, not at the best point so far
  long stall_generations = 0;   ///< ends after this many generations without progress (0 = off)
};

/// The phases auto plans for dimension n and evaluation budget B (0 = wall clock only): the
/// local phase, then CMA-ES (serial: BIPOP; batched: the polish, then BIPOP). A later phase is
/// shown with B - B1, or 0 when it runs only on what an earlier one leaves by ending early.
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
