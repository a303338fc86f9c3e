#include "tuner/pareto/nsga2.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "core/format.hpp"
#include "core/rng.hpp"
#include "core/schema.hpp"
#include "tuner/pareto/hypervolume.hpp"

namespace quadtune {

const EnumTable<Nsga2Survival>& nsga2_survival_table() {
  static const EnumTable<Nsga2Survival> t({
      {Nsga2Survival::Crowding, "crowding", "the cut front by crowding distance, largest first (Deb et al. 2002)"},
      {Nsga2Survival::Hypervolume, "hypervolume",
       "the cut front by hypervolume contribution, the least contributor removed one at a time (as SMS-EMOA)"},
  });
  return t;
}

const schema::Schema<Nsga2Options>& nsga2_options_schema() {
  using namespace schema;
  using O = Nsga2Options;
  static const Schema<O> s{
      "optimizer",
      {
          integer("population", &O::population,
                  at_least(0, "(0 = 4 ceil((10 + 2 n) / 4), at most 4 floor(max_evaluations / 100) and at least 8; else a "
                           "multiple of 4, at least 8)"),
                  "NSGA-II population N, the first batch"),
          number("crossover_probability", &O::crossover_probability, in_range({0.0, true}, {1.0, true}), "",
                 "NSGA-II probability that a parent pair is crossed (SBX)"),
          number("crossover_eta", &O::crossover_eta, non_negative(), "",
                 "NSGA-II SBX distribution index: larger keeps children nearer their parents"),
          number("swap_probability", &O::swap_probability, in_range({0.0, true}, {1.0, true}, "(0 = SBX alone)"), "",
                 "NSGA-II probability that a coordinate SBX does not cross is exchanged between the two children "
                 "(uniform crossover)"),
          number("mutation_probability", &O::mutation_probability, in_range({0.0, true}, {1.0, true}, "(0 = 1/n)"),
                 "", "NSGA-II probability that a coordinate of a child is mutated (polynomial mutation)"),
          number("mutation_eta", &O::mutation_eta, non_negative(), "",
                 "NSGA-II polynomial mutation distribution index: larger makes smaller steps"),
          integer("offspring", &O::offspring,
                  at_least(0, "(0 = the population; else a multiple of 2, at most the population)"),
                  "NSGA-II children per generation (lambda), the batch of every generation after the first"),
          enumeration("survival", &O::survival, &nsga2_survival_table,
                      "NSGA-II: how the front that does not fit into the next population is cut: crowding or "
                      "hypervolume"),
      },
      [](const O& o, const Schema<O>& sc) -> std::optional<Violation> {
        if (o.population > 0 && o.population < kNsga2MinPopulation)
          return sc.violation(o, "population", "below the smallest population, 8 (or 0 for the default)");
        if (o.population > 0 && o.population % 4 != 0)
          return sc.violation(o, "population",
                              "not a multiple of 4 (the tournaments take the population four at a time): "
                              "use 4 ceil(population / 4), or 0 for the default");
        if (o.offspring % 2 != 0)
          return sc.violation(o, "offspring",
                              "not a multiple of 2 (the children come in pairs): use offspring + 1, or 0 for "
                              "the population");
        if (o.population > 0 && o.offspring > o.population)
          return sc.violation(o, "offspring",
                              "more than the population of " + std::to_string(o.population) +
                                  " (two tournaments per individual at most): use at most the population, or 0");
        return std::nullopt;
      }};
  return s;
}

std::optional<std::string> Nsga2Options::validate() const { return nsga2_options_schema().validate(*this); }

int nsga2_default_population(int dim, long max_evaluations) {
  const int n = std::max(dim, 1);
  int population = std::max(kNsga2MinPopulation, 4 * ((10 + 2 * n + 3) / 4));
  if (max_evaluations > 0) {
    const long by_budget = 4 * (max_evaluations / (4L * kNsga2MinGenerations));
    population = static_cast<int>(std::max<long>(kNsga2MinPopulation, std::min<long>(population, by_budget)));
  }
  return population;
}

int nsga2_population(const Nsga2Options& o, int dim, long max_evaluations) {
  return o.population > 0 ? o.population : nsga2_default_population(dim, max_evaluations);
}

int nsga2_offspring(const Nsga2Options& o, int population) { return o.offspring > 0 ? o.offspring : population; }

namespace {

double nsga2_cost(double v) { return std::isnan(v) ? std::numeric_limits<double>::infinity() : v; }

double nsga2_now_s() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

bool nsga2_same_objectives(const PointScore& a, const PointScore& b) {
  for (std::size_t k = 0; k < a.objectives.size(); ++k)
    if (nsga2_cost(a.objectives[k]) != nsga2_cost(b.objectives[k])) return false;
  return true;
}

std::vector<std::size_t> nsga2_permutation(Rng& rng, std::size_t n) {
  std::vector<std::size_t> p(n);
  std::iota(p.begin(), p.end(), std::size_t{0});
  for (std::size_t i = n - 1; i > 0; --i) std::swap(p[i], p[static_cast<std::size_t>(rng.below(i + 1))]);
  return p;
}

/// beta_q of bounded SBX for the child whose spread its bound limits through `beta`.
double nsga2_sbx_beta_q(double u, double beta, double eta) {
  const double alpha = 2.0 - std::pow(beta, -(eta + 1.0));
  return u <= 1.0 / alpha ? std::pow(u * alpha, 1.0 / (eta + 1.0))
                          : std::pow(1.0 / (2.0 - u * alpha), 1.0 / (eta + 1.0));
}

struct Nsga2Member {
  Eigen::VectorXd x;
  PointScore score;
  long evaluation = 0;
  std::size_t rank = 0;
  double crowding = 0.0;
};

/// Whether survival can cut `front` by hypervolume: every member feasible, every objective finite.
bool measurable(std::span<const PointScore> scores, std::span<const std::size_t> front) {
  for (std::size_t i : front) {
    if (!scores[i].feasible()) return false;
    for (double v : scores[i].objectives)
      if (!std::isfinite(v)) return false;
  }
  return true;
}

/// The crowded comparison of a tournament: true when `a` wins (or ties).
bool nsga2_wins(const Nsga2Member& a, const Nsga2Member& b) {
  if (a.rank != b.rank) return a.rank < b.rank;
  return !(b.crowding > a.crowding);
}

}  // namespace

std::vector<std::vector<std::size_t>> nondominated_fronts(std::span<const PointScore> scores) {
  const std::size_t n = scores.size();
  std::vector<std::vector<std::size_t>> dominates(n);
  std::vector<std::size_t> dominated_by(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      if (constrained_dominates(scores[i], scores[j])) {
        dominates[i].push_back(j);
        ++dominated_by[j];
      } else if (constrained_dominates(scores[j], scores[i])) {
        dominates[j].push_back(i);
        ++dominated_by[i];
      }
    }
  }
  std::vector<std::vector<std::size_t>> fronts;
  std::vector<std::size_t> current;
  for (std::size_t i = 0; i < n; ++i)
    if (dominated_by[i] == 0) current.push_back(i);
  while (!current.empty()) {
    std::vector<std::size_t> next;
    for (std::size_t i : current)
      for (std::size_t j : dominates[i])
        if (--dominated_by[j] == 0) next.push_back(j);
    std::sort(next.begin(), next.end());
    fronts.push_back(std::move(current));
    current = std::move(next);
  }
  return fronts;
}

std::vector<double> crowding_distances(std::span<const PointScore> scores, std::span<const std::size_t> front) {
  const double inf = std::numeric_limits<double>::infinity();
  const std::size_t k = front.size();
  std::vector<double> d(k, 0.0);
  if (k <= 2) {
    std::fill(d.begin(), d.end(), inf);
    return d;
  }
  const std::size_t m = scores[front[0]].objectives.size();
  std::vector<std::size_t> order(k);
  for (std::size_t o = 0; o < m; ++o) {
    auto value = [&](std::size_t r) { return nsga2_cost(scores[front[r]].objectives[o]); };
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return value(a) < value(b); });
    d[order.front()] = inf;
    d[order.back()] = inf;
    const double range = value(order.back()) - value(order.front());
    if (!(range > 0.0) || !std::isfinite(range)) continue;
    for (std::size_t r = 1; r + 1 < k; ++r) d[order[r]] += (value(order[r + 1]) - value(order[r - 1])) / range;
  }
  return d;
}

std::vector<std::size_t> hypervolume_survivors(std::span<const PointScore> scores, std::span<const std::size_t> front,
                                               std::size_t keep) {
  const std::size_t k = front.size();
  std::vector<std::size_t> live(k);  // positions into front, in front order
  std::iota(live.begin(), live.end(), std::size_t{0});
  if (keep >= k) return live;
  const std::size_t m = scores[front[0]].objectives.size();
  const auto f = [&](std::size_t pos, std::size_t o) { return scores[front[pos]].objectives[o]; };
  // The ends: per objective o the smallest member, ties by o + 1, o + 2, ... (cyclically), then
  // front order. Kept as crowding keeps them: against a reference point near the front a
  // corner's exclusive part is a thin slab and would go first, and with it the front's extent.
  std::vector<bool> end(k, false);
  for (std::size_t o = 0; o < m; ++o) {
    const auto before = [&](std::size_t a, std::size_t b) {
      for (std::size_t j = 0; j < m; ++j) {
        const std::size_t c = (o + j) % m;
        if (f(a, c) != f(b, c)) return f(a, c) < f(b, c);
      }
      return false;
    };
    std::size_t best = 0;
    for (std::size_t q = 1; q < k; ++q)
      if (before(q, best)) best = q;
    end[best] = true;
  }
  std::vector<double> reference(m);
  for (std::size_t o = 0; o < m; ++o) {
    double lo = f(0, o), hi = f(0, o);
    for (std::size_t q = 1; q < k; ++q) lo = std::min(lo, f(q, o)), hi = std::max(hi, f(q, o));
    reference[o] = hi + (hi > lo ? (hi - lo) / 10.0 : std::max(std::abs(hi), 1.0) / 10.0);
  }
  // The exclusive contribution of each member left (+infinity for the ends).
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> contribution;
  const auto contributions = [&]() {
    contribution.assign(live.size(), inf);
    if (m == 2) {
      std::vector<std::size_t> by_f1(live.size());  // indices into live
      std::iota(by_f1.begin(), by_f1.end(), std::size_t{0});
      std::stable_sort(by_f1.begin(), by_f1.end(),
                       [&](std::size_t a, std::size_t b) { return f(live[a], 0) < f(live[b], 0); });
      for (std::size_t r = 1; r + 1 < by_f1.size(); ++r) {
        const std::size_t p = live[by_f1[r]], next = live[by_f1[r + 1]], prev = live[by_f1[r - 1]];
        if (!end[p]) contribution[by_f1[r]] = (f(next, 0) - f(p, 0)) * (f(prev, 1) - f(p, 1));
      }
      // The first in f1 order is always f1's end (points of a front with equal f1 are equal, and
      // both orders break that tie by front order). The last may be a later copy of f2's end:
      // its rectangle reaches the reference point, 0 high.
      if (!end[live[by_f1.back()]]) {
        const std::size_t p = live[by_f1.back()], prev = live[by_f1[by_f1.size() - 2]];
        contribution[by_f1.back()] = (reference[0] - f(p, 0)) * (f(prev, 1) - f(p, 1));
      }
      return;
    }
    std::vector<std::vector<double>> points;
    points.reserve(live.size());
    for (std::size_t pos : live) points.push_back(scores[front[pos]].objectives);
    const double all = hypervolume(points, reference);
    for (std::size_t i = 0; i < live.size(); ++i) {
      if (end[live[i]]) continue;
      std::swap(points[i], points.back());
      const double without = hypervolume(std::span<const std::vector<double>>(points.data(), points.size() - 1),
                                         reference);
      std::swap(points[i], points.back());
      contribution[i] = all - without;
    }
  };
  while (live.size() > keep) {
    contributions();
    std::size_t out = live.size();
    for (std::size_t i = 0; i < live.size(); ++i)
      if (out == live.size() || contribution[i] <= contribution[out]) out = i;  // the later on ties
    live.erase(live.begin() + static_cast<std::ptrdiff_t>(out));
  }
  return live;
}

Nsga2::Nsga2(Nsga2Options options, std::uint64_t seed) : options_(options), seed_(seed) {
  if (auto err = options_.validate()) throw std::invalid_argument(*err);
}

ParetoResult Nsga2::minimize(const ScoreObjective& objective, int dim, int objectives,
                             const std::optional<Eigen::VectorXd>& x0_unit,
                             const std::optional<std::vector<double>>& reference, const StopCriteria& stop,
                             const ParetoHooks& hooks) {
  check_minimize_arguments(dim, x0_unit, stop);
  if (objectives < 2) {
    throw std::invalid_argument("NSGA-II: objectives = " + std::to_string(objectives) +
                                ": must be at least 2 (one objective is a single-objective optimizer's job)");
  }
  if (reference) {
    if (reference->size() != static_cast<std::size_t>(objectives)) {
      throw std::invalid_argument("NSGA-II: the reference point has " + std::to_string(reference->size()) +
                                  " coordinates, the problem " + std::to_string(objectives) + " objectives");
    }
    for (std::size_t k = 0; k < reference->size(); ++k) {
      if (!std::isfinite((*reference)[k])) {
        throw std::invalid_argument("NSGA-II: reference[" + std::to_string(k) + "] = " +
                                    format_number((*reference)[k]) + ": must be finite");
      }
    }
  }
  if (stop.target_cost || stop.stagnation_generations > 0) {
    throw std::invalid_argument(std::string("NSGA-II: ") +
                                (stop.target_cost ? "budget.target_cost" : "budget.stagnation_generations") +
                                " is a single-objective rule: end a multi-objective run by max_evaluations, "
                                "max_generations or wall_seconds");
  }
  const int n_pop = nsga2_population(options_, dim, stop.max_evaluations);
  const auto N = static_cast<std::size_t>(n_pop);
  if (stop.max_evaluations > 0 && stop.max_evaluations < n_pop) {
    std::ostringstream os;
    os << "NSGA-II: stop.max_evaluations = " << stop.max_evaluations
       << " is less than the initial population of " << n_pop << " points";
    throw std::invalid_argument(os.str());
  }
  Nsga2Options sized = options_;  // the checks that need N, now that the default has its size
  sized.population = n_pop;
  if (auto e = sized.validate()) throw std::invalid_argument("NSGA-II: " + *e);
  const int n_children = nsga2_offspring(options_, n_pop);
  const auto lambda = static_cast<std::size_t>(n_children);
  const auto m = static_cast<std::size_t>(objectives);
  const double inf = std::numeric_limits<double>::infinity();
  const double p_cross = options_.crossover_probability;
  const double eta_c = options_.crossover_eta;
  const double p_swap = options_.swap_probability;
  const double p_mut = options_.mutation_probability > 0.0 ? options_.mutation_probability : 1.0 / dim;
  const double eta_m = options_.mutation_eta;

  const double start_s = nsga2_now_s();
  Rng rng(seed_);
  ParetoResult result;
  if (reference) result.reference = *reference;

  std::vector<FrontPoint> archive;            // feasible, mutually non-dominated, evaluation order
  std::optional<FrontPoint> least_infeasible; // smallest violation, the earliest on ties
  long batch_feasible = 0;

  auto archive_add = [&](const FrontPoint& p) {
    for (const FrontPoint& a : archive)
      if (constrained_dominates(a.score, p.score) || nsga2_same_objectives(a.score, p.score)) return;
    std::erase_if(archive, [&](const FrontPoint& a) { return constrained_dominates(p.score, a.score); });
    archive.push_back(p);
  };

  const char* stage = "the objective";
  auto evaluate = [&](const std::vector<Eigen::VectorXd>& points) {
    std::vector<PointScore> scores(points.size(), PointScore{std::vector<double>(m, inf), 0.0});
    stage = "the objective";
    objective(points, scores);
    if (scores.size() != points.size()) {
      std::ostringstream os;
      os << "returned " << scores.size() << " scores for " << points.size() << " points";
      throw std::runtime_error(os.str());
    }
    for (std::size_t i = 0; i < scores.size(); ++i) {
      if (scores[i].objectives.size() != m) {
        std::ostringstream os;
        os << "returned " << scores[i].objectives.size() << " objectives for point " << i << " of the batch, "
           << "expected " << m;
        throw std::runtime_error(os.str());
      }
      if (scores[i].violation < 0.0) {
        std::ostringstream os;
        os << "returned violation " << format_number(scores[i].violation) << " for point " << i
           << " of the batch: must be >= 0 (0 = feasible)";
        throw std::runtime_error(os.str());
      }
    }
    batch_feasible = 0;
    for (std::size_t i = 0; i < scores.size(); ++i) {
      FrontPoint p{points[i], scores[i], result.evaluations + static_cast<long>(i) + 1};
      if (p.score.feasible()) {
        ++batch_feasible;
        archive_add(p);
      } else if (!least_infeasible ||
                 nsga2_cost(p.score.violation) < nsga2_cost(least_infeasible->score.violation)) {
        least_infeasible = p;
      }
    }
    result.evaluations += static_cast<long>(points.size());
    return scores;
  };

  // The result's view of the archive: sorted, and least_infeasible only while nothing is feasible.
  auto publish = [&]() {
    result.front = archive;
    std::sort(result.front.begin(), result.front.end(), [](const FrontPoint& a, const FrontPoint& b) {
      for (std::size_t k = 0; k < a.score.objectives.size(); ++k) {
        const double x = nsga2_cost(a.score.objectives[k]), y = nsga2_cost(b.score.objectives[k]);
        if (x != y) return x < y;
      }
      return a.evaluation < b.evaluation;
    });
    result.least_infeasible = archive.empty() ? least_infeasible : std::nullopt;
    result.elapsed_s = nsga2_now_s() - start_s;
  };

  auto record = [&](long generation) {
    publish();
    std::vector<std::vector<double>> objs;
    objs.reserve(archive.size());
    for (const FrontPoint& a : archive) objs.push_back(a.score.objectives);
    ParetoRecord rec;
    rec.generation = generation;
    rec.evaluations = result.evaluations;
    rec.hypervolume = hypervolume(objs, result.reference);
    rec.front_size = static_cast<long>(archive.size());
    rec.feasible = batch_feasible;
    rec.elapsed_s = result.elapsed_s;
    result.history.push_back(rec);
    stage = "the on_generation hook";
    if (hooks.on_generation) hooks.on_generation(rec, result);
  };

  auto check = [&]() -> std::optional<StopReason> {
    stage = "the should_stop hook";
    if (hooks.should_stop && hooks.should_stop()) return StopReason::Interrupted;
    if (stop.max_generations > 0 && result.generations >= stop.max_generations) return StopReason::MaxGenerations;
    if (stop.max_evaluations > 0 && result.evaluations + n_children > stop.max_evaluations)
      return StopReason::MaxEvaluations;
    if (stop.wall_seconds > 0.0 && nsga2_now_s() - start_s >= stop.wall_seconds) return StopReason::WallClock;
    return std::nullopt;
  };

  // Ranks and crowding of `pool` (parents first, then children) and the N survivors.
  auto survive = [&](std::vector<Nsga2Member> pool) {
    std::vector<PointScore> scores;
    scores.reserve(pool.size());
    for (const Nsga2Member& p : pool) scores.push_back(p.score);
    std::vector<Nsga2Member> next;
    next.reserve(N);
    const auto fronts = nondominated_fronts(scores);
    for (std::size_t r = 0; r < fronts.size() && next.size() < N; ++r) {
      const std::vector<double> crowd = crowding_distances(scores, fronts[r]);
      std::vector<std::size_t> order(fronts[r].size());
      std::iota(order.begin(), order.end(), std::size_t{0});
      if (next.size() + fronts[r].size() > N) {
        if (options_.survival == Nsga2Survival::Hypervolume && measurable(scores, fronts[r]))
          order = hypervolume_survivors(scores, fronts[r], N - next.size());
        else
          std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return crowd[a] > crowd[b]; });
      }
      for (std::size_t i = 0; i < order.size() && next.size() < N; ++i) {
        Nsga2Member& member = pool[fronts[r][order[i]]];
        member.rank = r;
        member.crowding = crowd[order[i]];
        next.push_back(std::move(member));
      }
    }
    return next;
  };

  auto sbx = [&](Eigen::VectorXd& c1, Eigen::VectorXd& c2) {
    if (!(rng.uniform() < p_cross)) return;
    for (int j = 0; j < dim; ++j) {
      if (!(rng.uniform() < 0.5)) {
        if (p_swap > 0.0 && rng.uniform() < p_swap) std::swap(c1[j], c2[j]);
        continue;
      }
      const double y1 = std::min(c1[j], c2[j]);
      const double y2 = std::max(c1[j], c2[j]);
      if (!(y2 - y1 > 1e-14)) continue;
      const double u = rng.uniform();
      const double lower_q = nsga2_sbx_beta_q(u, 1.0 + 2.0 * y1 / (y2 - y1), eta_c);
      const double upper_q = nsga2_sbx_beta_q(u, 1.0 + 2.0 * (1.0 - y2) / (y2 - y1), eta_c);
      double lower = std::clamp(0.5 * ((y1 + y2) - lower_q * (y2 - y1)), 0.0, 1.0);
      double upper = std::clamp(0.5 * ((y1 + y2) + upper_q * (y2 - y1)), 0.0, 1.0);
      if (rng.uniform() < 0.5) std::swap(lower, upper);
      c1[j] = lower;
      c2[j] = upper;
    }
  };

  auto mutate = [&](Eigen::VectorXd& c) {
    const double p = eta_m + 1.0;
    for (int j = 0; j < dim; ++j) {
      if (!(rng.uniform() < p_mut)) continue;
      const double y = c[j];
      const double u = rng.uniform();
      double delta_q = 0.0;
      if (u < 0.5) {
        const double v = 2.0 * u + (1.0 - 2.0 * u) * std::pow(1.0 - y, p);
        delta_q = std::pow(v, 1.0 / p) - 1.0;
      } else {
        const double v = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * std::pow(y, p);
        delta_q = 1.0 - std::pow(v, 1.0 / p);
      }
      c[j] = std::clamp(y + delta_q, 0.0, 1.0);
    }
  };

  auto offspring = [&](const std::vector<Nsga2Member>& pop) {
    const std::vector<std::size_t> perm1 = nsga2_permutation(rng, N);
    const std::vector<std::size_t> perm2 = nsga2_permutation(rng, N);
    std::vector<Eigen::VectorXd> children;
    children.reserve(lambda);
    for (const auto* perm : {&perm1, &perm2}) {
      for (std::size_t i = 0; i + 3 < N && children.size() < lambda; i += 4) {
        const auto& p = *perm;
        const std::size_t a = nsga2_wins(pop[p[i]], pop[p[i + 1]]) ? p[i] : p[i + 1];
        const std::size_t b = nsga2_wins(pop[p[i + 2]], pop[p[i + 3]]) ? p[i + 2] : p[i + 3];
        Eigen::VectorXd c1 = pop[a].x, c2 = pop[b].x;
        sbx(c1, c2);
        mutate(c1);
        mutate(c2);
        children.push_back(std::move(c1));
        children.push_back(std::move(c2));
      }
    }
    return children;
  };

  auto members_of = [&](std::vector<Eigen::VectorXd>& points, std::vector<PointScore>& scores, long first) {
    std::vector<Nsga2Member> out(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      out[i].x = std::move(points[i]);
      out[i].score = std::move(scores[i]);
      out[i].evaluation = first + static_cast<long>(i);
    }
    return out;
  };

  std::optional<StopReason> reason;
  try {
    std::vector<Eigen::VectorXd> points(N, Eigen::VectorXd(dim));
    std::size_t first_random = 0;
    if (x0_unit) {
      points[0] = *x0_unit;
      first_random = 1;
    }
    // A warm start's points follow x0 (as many as fit); the rest of the population is uniform.
    for (std::size_t k = 0; k < options_.seeds.size() && first_random < N; ++k) {
      if (options_.seeds[k].size() != dim)
        throw std::invalid_argument("NSGA-II: a warm-start point has " + std::to_string(options_.seeds[k].size()) +
                                    " coordinates, the problem " + std::to_string(dim));
      points[first_random++] = options_.seeds[k].cwiseMax(0.0).cwiseMin(1.0);
    }
    for (std::size_t i = first_random; i < N; ++i)
      for (int j = 0; j < dim; ++j) points[i][j] = rng.uniform();
    std::vector<PointScore> scores = evaluate(points);
    if (!reference) {
      stage = "the default reference point";
      result.reference = pareto_default_reference(scores);
    }
    std::vector<Nsga2Member> population = survive(members_of(points, scores, 1));
    record(0);
    reason = check();
    while (!reason) {
      std::vector<Eigen::VectorXd> children = offspring(population);
      const long first = result.evaluations + 1;
      std::vector<PointScore> child_scores = evaluate(children);
      std::vector<Nsga2Member> pool = std::move(population);
      for (Nsga2Member& c : members_of(children, child_scores, first)) pool.push_back(std::move(c));
      population = survive(std::move(pool));
      ++result.generations;
      record(result.generations);
      reason = check();
    }
  } catch (...) {
    fail_with_current_exception(result, stage);
    reason = StopReason::Failed;
  }
  publish();
  result.reason = *reason;
  return result;
}

}  // namespace quadtune
