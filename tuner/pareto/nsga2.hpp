#pragma once
// NSGA-II (Deb, Pratap, Agarwal & Meyarivan, "A fast and elitist multiobjective genetic
// algorithm: NSGA-II", IEEE TEVC 6(2), 2002) on the unit cube, with the paper's constrained
// domination (pareto_optimizer.hpp) throughout: a feasible point beats an infeasible one,
// of two infeasible ones the smaller violation wins.
//
// One generation, population N (a multiple of 4), lambda children (offspring: N by default,
// any even number up to N):
//   1. selection: two random permutations of the population; the first, then the second, is
//      read four at a time, and two binary tournaments on (a, b) and (c, d) give a parent pair,
//      until there are lambda / 2 pairs. The crowded comparison decides a tournament: the lower
//      non-domination rank wins, at equal rank the larger crowding distance, at equal both the
//      first of the two. With lambda = N (Deb's generation) every individual enters exactly two
//      tournaments; with N / 2 one, from the first permutation (the second is drawn all the same,
//      so that the random numbers do not depend on lambda's use of it).
//   2. variation, pair by pair: simulated binary crossover (SBX; Deb & Agrawal, "Simulated
//      binary crossover for continuous search space", Complex Systems 9, 1995) with
//      probability crossover_probability; each coordinate is crossed with probability 1/2 and
//      only where the parents differ by more than 1e-14. A coordinate SBX leaves alone is
//      exchanged between the two children with probability swap_probability (uniform
//      crossover, Syswerda 1989; 0, the default, = Deb's SBX alone; with 1/2 each child takes
//      every coordinate from either parent alike). For y1 < y2 in [0, 1] and u uniform,
//      the bounded variant of Deb's reference code (each child's spread limited by its own
//      bound):
//        beta  = 1 + 2 (y1 - 0) / (y2 - y1)   (lower child)  or  1 + 2 (1 - y2) / (y2 - y1)  (upper),
//        alpha = 2 - beta^-(eta_c + 1),
//        beta_q = (u alpha)^(1/(eta_c + 1))               if u <= 1 / alpha,
//                 (1 / (2 - u alpha))^(1/(eta_c + 1))     otherwise,
//        c_lower = (y1 + y2 - beta_q (y2 - y1)) / 2,   c_upper = (y1 + y2 + beta_q (y2 - y1)) / 2,
//      clipped to [0, 1], and a second uniform < 1/2 swaps which child takes which.
//      Then polynomial mutation (Deb & Goyal 1996, the bounded form of Deb's code) of each
//      coordinate of each child with probability mutation_probability (0 = 1/dim): with
//      u uniform, delta_1 = y, delta_2 = 1 - y, p = eta_m + 1,
//        u <  1/2:  delta_q = (2u + (1 - 2u) (1 - delta_1)^p)^(1/p) - 1,
//        u >= 1/2:  delta_q = 1 - (2(1 - u) + 2(u - 1/2) (1 - delta_2)^p)^(1/p),
//        y <- clip(y + delta_q, 0, 1),
//      so a coordinate never leaves the cube and a mutation at a bound never pushes outwards.
//   3. the lambda children are ONE batch of the objective. lambda < N is a step towards the
//      steady-state selection of SMS-EMOA (Beume et al. 2007) and ssNSGA-II (Durillo et al.
//      2009): the population is sorted again after fewer evaluations.
//   4. survival, (mu + lambda): parents and children together (parents first) are sorted into
//      non-domination fronts (the fast non-dominated sort, section III-A); whole fronts fill
//      the next population in rank order; the front that does not fit is cut by hypervolume
//      contribution (survival = "hypervolume", the default: hypervolume_survivors, below; a
//      front with an infeasible point or a non-finite objective is cut by crowding), or with
//      survival = "crowding" taken by crowding distance, largest first (ties: parents, in
//      population order, before children, in batch order). Crowding
//      distance (section III-B): per objective, the front sorted by it (ties by position),
//      the two ends get +infinity and every other point adds (f_next - f_prev) / (f_max - f_min)
//      (an objective constant on the front, or with an infinite range, adds nothing to the
//      interior points).
// The initial population is one batch too: x0, when given, as member 0, then a warm start's
// points (Nsga2Options::seeds, as many as fit), the rest uniform.
//
// Besides the population, the run keeps an archive: every feasible point evaluated that no
// other evaluated point dominates (duplicates: the earliest). It is ParetoResult::front,
// sorted by the first objective, then the second, ...; while no point is feasible the front
// is empty and least_infeasible holds the evaluated point of smallest violation (the
// earliest on ties). After each generation (0 = the initial population): the hypervolume of
// the archive (tuner/pareto/hypervolume.hpp) against the reference point (given, or
// pareto_default_reference of the initial population's scores, fixed then), a ParetoRecord,
// on_generation, then the stopping rules in this order: should_stop (Interrupted),
// max_generations (completed generations, the initial population not counted),
// max_evaluations (a generation that would exceed it is not started: each is lambda points),
// wall_seconds.
//
// Objectives and violations: NaN counts as +infinity (pareto_optimizer.hpp). A negative
// violation, a score with another number of objectives or a batch of another size fails the
// run, like an exception from the objective or a hook (StopReason::Failed, the message of
// fail_with_current_exception).
//
// Determinism: every random number comes from one Rng(seed), in this order:
//   initial population: members 1..N-1 (0..N-1 without x0), dim uniforms each, coordinate by
//     coordinate;
//   per generation: the two permutations (Fisher-Yates from the last position down, one
//     Rng::below per position, N - 1 each); then per parent pair, in order: one uniform
//     (cross?), and if crossed, per coordinate one uniform (this coordinate?) and, for a
//     coordinate crossed where the parents differ, two more (u, then the swap), for one not
//     crossed one more (exchange?) when swap_probability > 0; then the
//     mutation of child 1 and of child 2: per coordinate one uniform (mutate?) and, when
//     mutated, one more (u).
// So the points asked are a function of the seed and of the scores given back: runs are
// identical at any thread or rank count and resume by replay (tuner/evaluation/checkpoint.hpp).
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/enum_table.hpp"
#include "tuner/pareto/pareto_optimizer.hpp"

namespace quadtune {

namespace schema {
template <class S>
struct Schema;
}

/// How survival cuts the front that does not fit into the next population (step 4).
enum class Nsga2Survival {
  Crowding,     ///< by crowding distance, largest first (Deb et al. 2002)
  Hypervolume,  ///< by hypervolume contribution, the least contributor removed one at a time
};
[[nodiscard]] const EnumTable<Nsga2Survival>& nsga2_survival_table();

struct Nsga2Options {
  /// N; 0 = nsga2_default_population(dim, max_evaluations); else a multiple of 4, at least 8.
  int population = 0;
  double crossover_probability = 0.9;  ///< per parent pair, in [0, 1]
  double crossover_eta = 15.0;         ///< SBX distribution index eta_c >= 0: larger, children nearer their parents
  /// Per coordinate SBX leaves alone (a crossed pair), in [0, 1]: the chance the two children
  /// exchange it; 0 (the default) is Deb's SBX alone. 1/2 raises the hypervolume on ZDT1-3 and
  /// DTLZ2 at every budget (25 seeds) but not on the controller problems, and lowers it on
  /// SC helix-T at 20,000 evaluations (docs/pareto.md#nsga-ii).
  double swap_probability = 0.0;
  double mutation_probability = 0.0;   ///< per coordinate, in [0, 1]; 0 = 1/dim
  double mutation_eta = 20.0;          ///< polynomial mutation index eta_m >= 0: larger, smaller steps
  /// lambda, the children of a generation (one batch); 0 = N (Deb's generation); else a multiple
  /// of 2 from 2 to N. N / 2 raises the hypervolume on ZDT1-3 at every budget and on DTLZ2
  /// at 1,000 and 5,000 evaluations (25 seeds), but not on the controller problems, and halves
  /// the batch (docs/pareto.md#nsga-ii).
  int offspring = 0;
  /// The hypervolume survival by default: better than crowding on DTLZ2 at every budget, on
  /// ZDT1-3 at 20,000 evaluations and on SC helix-T at 20,000, no worse elsewhere (25 seeds,
  /// bench/results/pareto/seeds-25/).
  Nsga2Survival survival = Nsga2Survival::Hypervolume;
  /// Not a job-file key: a warm start's points (unit cube), members 1.. of the initial population
  /// after x0 (0.. without it), as many as fit (tuner/jobs/warm_start.hpp).
  std::vector<Eigen::VectorXd> seeds;

  /// "optimizer.<field> = <value>: ..." (nsga2_options_schema()).
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// The smallest population accepted: two tournaments of four in each permutation.
inline constexpr int kNsga2MinPopulation = 8;

/// The generations a default population leaves room for within an evaluation budget.
inline constexpr int kNsga2MinGenerations = 25;

/// 4 ceil((10 + 2 dim) / 4): 12 for one gain, 40 for the 15 PC gains, 72 for ZDT's 30
/// variables. Grows with the dimension (more coordinates to mix), a multiple of 4 (the
/// tournaments take the population four at a time), at least kNsga2MinPopulation. With an
/// evaluation budget B (> 0) it is at most 4 floor(B / (4 kNsga2MinGenerations)), so that the
/// run has about 25 generations at least, and never below kNsga2MinPopulation: at 1,000
/// evaluations 40 for ZDT's 30 variables and SC's 24 gains, not 72 and 60. Why: at 1,000
/// evaluations the smaller population raised the hypervolume on ZDT1-3 (A = 0.93-1.00 over
/// 25 seeds) and on SC helix-T (A = 0.77 over 20), for pagmo's NSGA-II as much
/// (docs/pareto.md#nsga-ii). B >= 8 therefore always affords the initial population.
[[nodiscard]] int nsga2_default_population(int dim, long max_evaluations = 0);
/// options.population, or the default for `dim` and the budget (0 = none).
[[nodiscard]] int nsga2_population(const Nsga2Options& options, int dim, long max_evaluations = 0);

/// lambda for a population of N: options.offspring, or N when it is 0.
[[nodiscard]] int nsga2_offspring(const Nsga2Options& options, int population);

/// NSGA-II's keys of the [optimizer] table.
[[nodiscard]] const schema::Schema<Nsga2Options>& nsga2_options_schema();

/// The fast non-dominated sort under constrained domination: the fronts in rank order (front
/// 0 is nondominated(scores)), each in index order.
[[nodiscard]] std::vector<std::vector<std::size_t>> nondominated_fronts(std::span<const PointScore> scores);

/// The crowding distance of each member of `front` (indices into `scores`), aligned with it.
/// Fronts of one or two points: all +infinity.
[[nodiscard]] std::vector<double> crowding_distances(std::span<const PointScore> scores,
                                                     std::span<const std::size_t> front);

/// Survival by hypervolume (Nsga2Survival::Hypervolume; the selection of SMS-EMOA, Beume,
/// Naujoks & Emmerich 2007, applied to the front NSGA-II cuts): which `keep` members of `front`
/// (indices into `scores`; mutually non-dominated, feasible, finite objectives) survive, as
/// positions into `front` in increasing order. Each objective's smallest member is an end
/// (ties: by the next objectives in cyclic order, then front order) and is kept, as crowding
/// keeps the ends. Of the others, the member of least exclusive contribution HV(S) - HV(S
/// minus it) is removed, S the members left, until `keep` are left; ties: the later in front
/// order goes; when only the ends are left and still too many, the later goes. Two
/// objectives: the contribution is the rectangle to the neighbours in f1 order, (f1_next - f1)
/// (f2_prev - f2), 0 for a duplicate. More: by hypervolume() against r_k = max_k + (max_k -
/// min_k) / 10 over the front (+ max(|max_k|, 1) / 10 when the range is 0).
[[nodiscard]] std::vector<std::size_t> hypervolume_survivors(std::span<const PointScore> scores,
                                                             std::span<const std::size_t> front, std::size_t keep);

class Nsga2 final : public ParetoOptimizer {
 public:
  /// Throws std::invalid_argument when the options are invalid.
  Nsga2(Nsga2Options options, std::uint64_t seed);

  [[nodiscard]] std::string name() const override { return "nsga2"; }
  /// Throws std::invalid_argument (besides the interface's cases) for objectives < 2, a
  /// reference of the wrong size or not finite, a max_evaluations below the initial
  /// population, or a target_cost or stagnation rule (single-objective rules).
  [[nodiscard]] ParetoResult minimize(const ScoreObjective& objective, int dim, int objectives,
                                      const std::optional<Eigen::VectorXd>& x0_unit,
                                      const std::optional<std::vector<double>>& reference,
                                      const StopCriteria& stop, const ParetoHooks& hooks) override;

  [[nodiscard]] const Nsga2Options& options() const { return options_; }

 private:
  Nsga2Options options_;
  std::uint64_t seed_;
};

}  // namespace quadtune
