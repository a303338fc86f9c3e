#include "tuner/optimizers/cuckoo_search.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "core/rng.hpp"
#include "core/schema.hpp"
#include "tuner/optimizers/levy.hpp"

namespace quadtune {

const schema::Schema<CuckooOptions>& cuckoo_options_schema() {
  using namespace schema;
  using C = CuckooOptions;
  static const Schema<C> s{
      "optimizer",
      {
          // Fewer nests leave the discovery phase (differences of random nest pairs) nothing to mix.
          integer("nests", &C::nests, at_least(5), "population n (paper: 15)"),
          number("pa", &C::pa, in_range({0.0, true}, {1.0, true}), "",
                 "discovery probability: a coordinate moves when U(0,1) > pa"),
          number("beta", &C::beta, in_range({0.0, false}, {2.0, false}), "", "Lévy exponent"),
          number("alpha", &C::alpha, positive(), "",
                 "Lévy step scale, relative to the distance to the best nest"),
      },
      {}};
  return s;
}

std::optional<std::string> CuckooOptions::validate() const { return cuckoo_options_schema().validate(*this); }

CuckooSearch::CuckooSearch(CuckooOptions options, std::uint64_t seed)
    : options_(options), seed_(seed) {
  if (auto err = options_.validate()) throw std::invalid_argument(*err);
}

namespace {

using Population = std::vector<Eigen::VectorXd>;

double clip01(double x) { return std::clamp(x, 0.0, 1.0); }

std::vector<std::size_t> permutation(Rng& rng, std::size_t n) {
  std::vector<std::size_t> p(n);
  std::iota(p.begin(), p.end(), std::size_t{0});
  for (std::size_t k = n - 1; k >= 1; --k) {
    const auto j = static_cast<std::size_t>(rng.below(k + 1));
    std::swap(p[k], p[j]);
  }
  return p;
}

std::size_t first_argmin(const std::vector<double>& f) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < f.size(); ++i)
    if (f[i] < f[best]) best = i;
  return best;
}

}  // namespace

OptimizerResult CuckooSearch::minimize(const BatchObjective& objective, int dim,
                                       const std::optional<Eigen::VectorXd>& x0_unit,
                                       const StopCriteria& stop, const RunHooks& hooks) {
  check_minimize_arguments(dim, x0_unit, stop);
  const auto n = static_cast<std::size_t>(options_.nests);
  const long batch = options_.nests;
  if (stop.max_evaluations > 0 && stop.max_evaluations < batch) {
    std::ostringstream os;
    os << "cuckoo search: stop.max_evaluations = " << stop.max_evaluations
       << " is less than one population of " << batch << " nests";
    throw std::invalid_argument(os.str());
  }
  const double sigma_u = mantegna_sigma_u(options_.beta);
  const double inf = std::numeric_limits<double>::infinity();

  Rng rng(seed_);
  RunMonitor monitor(stop, hooks);
  OptimizerResult result;
  result.best_cost = inf;

  Population nests(n, Eigen::VectorXd::Zero(dim));
  for (auto& x : nests)
    for (int j = 0; j < dim; ++j) x[j] = rng.uniform();
  if (x0_unit) nests[0] = *x0_unit;
  std::vector<double> fitness(n, inf);
  std::size_t best = 0;

  Population trial(n, Eigen::VectorXd::Zero(dim));
  std::vector<double> trial_cost(n);
  const char* stage = "the objective";

  // Evaluates `points` into `costs` (NaN -> +inf); throws on a misbehaving objective.
  auto evaluate = [&](const Population& points, std::vector<double>& costs) {
    stage = "the objective";
    evaluate_batch(objective, points, costs, result);
  };
  // x'_i replaces x_i only from its own slot, ties included (Yang's get_best_nest).
  auto replace_and_update_best = [&] {
    for (std::size_t i = 0; i < n; ++i) {
      if (trial_cost[i] <= fitness[i]) {
        nests[i] = trial[i];
        fitness[i] = trial_cost[i];
      }
    }
    best = first_argmin(fitness);
    result.best_cost = fitness[best];
    result.best_unit = nests[best];
  };
  auto record = [&](long generation, const std::vector<double>& costs) {
    stage = "the on_batch hook";
    monitor.record(result, generation, costs);
    stage = "the should_stop hook";
  };

  std::optional<StopReason> reason;
  try {
    evaluate(nests, fitness);
    best = first_argmin(fitness);
    result.best_cost = fitness[best];
    result.best_unit = nests[best];
    record(0, fitness);
    reason = monitor.check(result, false, batch);

    while (!reason) {
      const long generation = result.generations + 1;
      // 1. Lévy flights around every nest, scaled by its distance to the best.
      const Eigen::VectorXd xbest = nests[best];
      for (std::size_t i = 0; i < n; ++i) {
        for (int j = 0; j < dim; ++j) {
          const double step = levy_step(rng, options_.beta, sigma_u);
          const double z = rng.normal();
          const double x = nests[i][j];
          const double diff = x - xbest[j];
          // diff = 0 (the best nest) must stay put even for an infinite step.
          const double moved = diff == 0.0 ? x : x + options_.alpha * step * diff * z;
          trial[i][j] = std::isnan(moved) ? x : clip01(moved);
        }
      }
      evaluate(trial, trial_cost);
      replace_and_update_best();
      record(generation, trial_cost);
      if ((reason = monitor.check(result, false, batch))) break;

      // 2. Discovery: a fraction pa of the coordinates is rebuilt from random nest differences.
      std::vector<unsigned char> keep(n * static_cast<std::size_t>(dim));
      for (std::size_t i = 0; i < n; ++i)
        for (int j = 0; j < dim; ++j)
          keep[i * static_cast<std::size_t>(dim) + static_cast<std::size_t>(j)] = rng.uniform() > options_.pa;
      const double r = rng.uniform();
      const std::vector<std::size_t> p1 = permutation(rng, n);
      const std::vector<std::size_t> p2 = permutation(rng, n);
      for (std::size_t i = 0; i < n; ++i) {
        for (int j = 0; j < dim; ++j) {
          const bool k = keep[i * static_cast<std::size_t>(dim) + static_cast<std::size_t>(j)] != 0;
          const double x = nests[i][j];
          trial[i][j] = k ? clip01(x + r * (nests[p1[i]][j] - nests[p2[i]][j])) : x;
        }
      }
      evaluate(trial, trial_cost);
      replace_and_update_best();
      result.generations = generation;
      record(generation, trial_cost);
      reason = monitor.check(result, true, batch);
    }
  } catch (...) {
    fail_with_current_exception(result, stage);
    reason = StopReason::Failed;
  }
  result.reason = *reason;
  result.elapsed_s = monitor.elapsed_s();
  return result;
}

}  // namespace quadtune
