#pragma once
// NLopt's derivative-free algorithms behind the Optimizer interface, on the unit cube.
//
// NLopt evaluates one point at a time, so each evaluation is a batch of one (no parallelism).
// The history gets one record per `record_every` evaluations (best so far, median of the
// group), and a "generation" here is such a group: max_generations and stagnation count them.
// The seed goes to nlopt::srand before each run (NLopt's generator is thread-local, so a run
// is reproducible on its own thread).
//
// Safety (docs/optimizers.md#nlopt-safety): the wrapper does not trust NLopt's stops or its
// returned point.
//  - The result is the best point ever evaluated (first of the lowest cost), kept by the
//    callback; NLopt's returned x is ignored (LN_PRAXIS, for one, can return a point worse
//    than its best).
//  - max_evaluations is passed as maxeval and enforced in the callback: the evaluation after
//    the last one allowed is never made (LN_PRAXIS overruns maxeval by a few), NLopt is
//    stopped with force_stop. Target, stagnation, wall clock and should_stop are checked
//    after every evaluation and stop it the same way; the wall clock is also NLopt's maxtime.
//  - NLopt never sees a non-finite cost: +inf and NaN are passed as a finite stand-in above
//    every cost seen (HUGE_VAL sends LN_NEWUOA_BOUND into an endless loop that never calls
//    back); the result keeps the true cost.
// Local methods (LN_*) start from x0 (default: the centre, 0.5 per coordinate); global ones
// (GN_*) ignore it.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tuner/optimizers/optimizer.hpp"

namespace quadtune {

namespace schema {
template <class S>
struct Schema;
}

struct NloptOptions {
  std::string local_algorithm = "LN_SBPLX";  ///< the local method MLSL runs from its samples
  int population = 0;     ///< CRS2/ISRES/ESCH/MLSL population; 0 = NLopt's default
  double xtol_rel = 0.0;  ///< NLopt relative x tolerance; 0 = off
  double ftol_rel = 0.0;  ///< NLopt relative f tolerance; 0 = off
  int record_every = 15;  ///< evaluations per history record (and per "generation")

  /// "optimizer.<field> = <value>: ..." (nlopt_options_schema()).
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// NLopt's keys of the [optimizer] table (record_every is validated but not a job-file key).
[[nodiscard]] const schema::Schema<NloptOptions>& nlopt_options_schema();

/// The algorithms offered, global first: GN_DIRECT, GN_DIRECT_L, GN_DIRECT_L_RAND,
/// GN_CRS2_LM, GN_ISRES, GN_ESCH, GN_MLSL_LDS, LN_SBPLX, LN_NELDERMEAD, LN_BOBYQA,
/// LN_COBYLA, LN_PRAXIS, LN_NEWUOA_BOUND.
[[nodiscard]] const std::vector<std::string>& nlopt_algorithm_names();
/// The local ones (LN_*), usable as NloptOptions::local_algorithm.
[[nodiscard]] const std::vector<std::string>& nlopt_local_algorithm_names();

class NloptOptimizer final : public Optimizer {
 public:
  /// `algorithm` is one of nlopt_algorithm_names() (case-insensitive). Throws
  /// std::invalid_argument for an unknown algorithm or invalid options.
  NloptOptimizer(const std::string& algorithm, NloptOptions options, std::uint64_t seed);

  [[nodiscard]] std::string name() const override { return algorithm_; }
  [[nodiscard]] OptimizerResult minimize(const BatchObjective& objective, int dim,
                                         const std::optional<Eigen::VectorXd>& x0_unit,
                                         const StopCriteria& stop, const RunHooks& hooks) override;

 private:
  std::string algorithm_;
  NloptOptions options_;
  std::uint64_t seed_;
};

}  // namespace quadtune
