#include "tuner/robust/robust_aggregate.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "core/schema.hpp"

namespace quadtune {

const EnumTable<AggregateKind>& aggregate_kind_table() {
  static const EnumTable<AggregateKind> t({
      {AggregateKind::Mean, "mean", "the weighted mean of the cases"},
      {AggregateKind::Worst, "worst", "the worst case"},
      {AggregateKind::CVaR, "cvar",
       "CVaR: the weighted mean of the worst `1 - cvar_level` of the cases (Rockafellar-Uryasev)"},
      {AggregateKind::MeanPlusStd, "mean_plus_std", "mean + kappa x std"},
  });
  return t;
}

const char* aggregate_kind_name(AggregateKind kind) { return aggregate_kind_table().name(kind).data(); }

const schema::Schema<AggregateOptions>& aggregate_options_schema() {
  using namespace schema;
  using A = AggregateOptions;
  static const Schema<A> s{
      "objective",
      {
          enumeration("aggregate", &A::kind, &aggregate_kind_table,
                      "how a candidate's case costs become one (docs/robust.md#aggregates)"),
          number("cvar_level", &A::alpha, in_range({0.0, false}, {1.0, false}), "",
                 "`\"cvar\"` only: the worst 1 - cvar_level of the probability mass counts")
              .only_when([](const A& a) { return a.kind == AggregateKind::CVaR; },
                         "applies to aggregate = \"cvar\" only"),
          number("kappa", &A::kappa, non_negative(), "", "`\"mean_plus_std\"` only: weight of the std")
              .only_when([](const A& a) { return a.kind == AggregateKind::MeanPlusStd; },
                         "applies to aggregate = \"mean_plus_std\" only"),
          enumeration("mode", &A::mode, &objective_mode_table,
                      "one cost, or a Pareto front over `objectives` (docs/pareto.md)"),
          custom<A>("objectives", "array of strings", "", "two or more of \"tracking\", \"mechanical\", "
                    "\"electrical\", \"L\"", "", "`\"pareto\"` only: the terms set against each other, "
                    "each aggregated over the cases by `aggregate`")
              .only_when([](const A& a) { return a.mode == ObjectiveMode::Pareto; },
                         "applies to mode = \"pareto\" only"),
      },
      [](const A& a, const Schema<A>& sc) -> std::optional<Violation> {
        if (a.mode != ObjectiveMode::Pareto) return std::nullopt;
        if (a.objectives.size() < 2)
          return Violation{"objectives", sc.path("objectives") + ": a Pareto job needs two or more objectives (got " +
                                             std::to_string(a.objectives.size()) + "); use mode = \"single\" for one"};
        for (std::size_t i = 0; i < a.objectives.size(); ++i)
          for (std::size_t j = 0; j < i; ++j)
            if (a.objectives[i] == a.objectives[j])
              return Violation{"objectives", sc.path("objectives") + ": \"" + objective_term_name(a.objectives[i]) +
                                                 "\" is listed twice"};
        return std::nullopt;
      }};
  return s;
}

std::optional<std::string> AggregateOptions::validate() const { return aggregate_options_schema().validate(*this); }

double aggregate(const AggregateOptions& options, std::span<const double> costs,
                 std::span<const double> weights) {
  if (auto err = options.validate()) throw std::invalid_argument(*err);
  const std::size_t n = costs.size();
  if (n == 0) throw std::invalid_argument("aggregate: no costs");
  if (!weights.empty() && weights.size() != n)
    throw std::invalid_argument("aggregate: " + std::to_string(weights.size()) + " weights for " +
                                std::to_string(n) + " costs");
  double total = 0.0;
  for (double w : weights) {
    if (!(std::isfinite(w) && w >= 0.0))
      throw std::invalid_argument("aggregate: weights must be finite and >= 0");
    total += w;
  }
  if (!weights.empty() && !(total > 0.0))
    throw std::invalid_argument("aggregate: the weights sum to 0");
  auto p = [&](std::size_t i) {
    return weights.empty() ? 1.0 / static_cast<double>(n) : weights[i] / total;
  };
  // NaN never compares greater, so the ordered aggregates would silently drop it.
  for (double x : costs)
    if (std::isnan(x)) return x;

  double mean = 0.0;
  for (std::size_t i = 0; i < n; ++i) mean += p(i) * costs[i];

  switch (options.kind) {
    case AggregateKind::Mean:
      return mean;
    case AggregateKind::Worst: {
      double worst = -INFINITY;
      for (std::size_t i = 0; i < n; ++i)
        if (p(i) > 0.0) worst = std::max(worst, costs[i]);
      return worst;
    }
    case AggregateKind::MeanPlusStd: {
      if (std::isinf(mean)) return mean;
      double var = 0.0;
      for (std::size_t i = 0; i < n; ++i) var += p(i) * (costs[i] - mean) * (costs[i] - mean);
      return mean + options.kappa * std::sqrt(var);
    }
    case AggregateKind::CVaR: {
      std::vector<std::size_t> order(n);
      std::iota(order.begin(), order.end(), std::size_t{0});
      // Stable, so equal costs are taken in scenario order and the result does not depend on
      // the sort's implementation.
      std::stable_sort(order.begin(), order.end(),
                       [&](std::size_t a, std::size_t b) { return costs[a] > costs[b]; });
      const double tail = 1.0 - options.alpha;
      double remaining = tail, sum = 0.0;
      for (std::size_t i : order) {
        const double take = std::min(p(i), remaining);
        if (take > 0.0) sum += take * costs[i];
        remaining -= take;
        // Rounding of the normalised weights can leave a remainder of a few ulps; it is not
        // mass that belongs to the next sample.
        if (remaining <= 1e-15 * tail) break;
      }
      return sum / (tail - std::max(remaining, 0.0));
    }
  }
  return mean;
}

}  // namespace quadtune
