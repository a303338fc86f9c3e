#include "tuner/pareto/pareto_optimizer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace quadtune {

ParetoOptimizer::~ParetoOptimizer() = default;

namespace {

// NaN reads as +infinity everywhere in domination, so a point that failed to score can never
// dominate one that did.
double pareto_as_cost(double v) { return std::isnan(v) ? std::numeric_limits<double>::infinity() : v; }

}  // namespace

bool constrained_dominates(const PointScore& a, const PointScore& b) {
  const double va = pareto_as_cost(a.violation);
  const double vb = pareto_as_cost(b.violation);
  const bool fa = va == 0.0;
  const bool fb = vb == 0.0;
  if (fa != fb) return fa;
  if (!fa) return va < vb;
  const std::size_t m = std::min(a.objectives.size(), b.objectives.size());
  bool better = false;
  for (std::size_t k = 0; k < m; ++k) {
    const double x = pareto_as_cost(a.objectives[k]);
    const double y = pareto_as_cost(b.objectives[k]);
    if (x > y) return false;
    if (x < y) better = true;
  }
  return better;
}

std::vector<std::size_t> nondominated(std::span<const PointScore> scores) {
  const bool any_feasible = std::any_of(scores.begin(), scores.end(), [](const PointScore& s) { return s.feasible(); });
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < scores.size(); ++i) {
    if (any_feasible && !scores[i].feasible()) continue;
    bool dominated = false;
    for (std::size_t j = 0; j < scores.size() && !dominated; ++j)
      dominated = j != i && constrained_dominates(scores[j], scores[i]);
    if (!dominated) out.push_back(i);
  }
  return out;
}

std::vector<double> pareto_default_reference(std::span<const PointScore> scores) {
  if (scores.empty()) throw std::invalid_argument("pareto_default_reference: no scores to take the reference from");
  const std::size_t m = scores.front().objectives.size();
  const bool any_feasible = std::any_of(scores.begin(), scores.end(), [](const PointScore& s) { return s.feasible(); });
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> ideal(m, inf), nadir(m, -inf);
  for (const PointScore& s : scores) {
    if (any_feasible && !s.feasible()) continue;
    if (s.objectives.size() != m) {
      throw std::invalid_argument("pareto_default_reference: a score has " + std::to_string(s.objectives.size()) +
                                  " objectives, the first " + std::to_string(m));
    }
    for (std::size_t k = 0; k < m; ++k) {
      // A point that failed (inf, NaN) says nothing about the scale of the objective.
      if (!std::isfinite(s.objectives[k])) continue;
      ideal[k] = std::min(ideal[k], s.objectives[k]);
      nadir[k] = std::max(nadir[k], s.objectives[k]);
    }
  }
  std::vector<double> ref(m);
  for (std::size_t k = 0; k < m; ++k) {
    if (!(nadir[k] >= ideal[k])) {
      std::ostringstream os;
      os << "pareto_default_reference: objective " << k << " has no finite value among the " << scores.size()
         << " points: give the reference point explicitly";
      throw std::invalid_argument(os.str());
    }
    const double range = nadir[k] - ideal[k];
    ref[k] = range > 0.0 ? nadir[k] + 0.1 * range : nadir[k] + 0.1 * std::max(std::abs(nadir[k]), 1.0);
  }
  return ref;
}

void fail_with_current_exception(ParetoResult& result, const char* stage) {
  // One wording for every optimizer: borrow the single-objective one.
  OptimizerResult r;
  r.evaluations = result.evaluations;
  fail_with_current_exception(r, stage);
  result.reason = StopReason::Failed;
  result.message = r.message;
}

std::string stop_reason_sentence(const ParetoResult& result, const StopCriteria& stop) {
  OptimizerResult r;
  r.evaluations = result.evaluations;
  r.generations = result.generations;
  r.reason = result.reason;
  r.message = result.message;
  return stop_reason_sentence(r, stop);
}

}  // namespace quadtune
