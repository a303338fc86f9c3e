#include "study/front_dominance.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace quadtune {

std::optional<double> front_cost_at(const std::vector<std::array<double, 2>>& points, double level) {
  std::optional<double> best;
  for (const auto& p : points)
    if (p[0] <= level && (!best || p[1] < *best)) best = p[1];
  return best;
}

FrontComparison compare_fronts(std::span<const NamedFront> fronts, std::span<const double> percentiles) {
  for (double p : percentiles)
    if (!(p >= 0.0 && p <= 100.0))
      throw std::invalid_argument("compare_fronts: percentile " + std::to_string(p) + " outside [0, 100]");
  std::vector<const NamedFront*> used;
  for (const NamedFront& f : fronts) {
    for (const auto& p : f.points)
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]))
        throw std::invalid_argument("compare_fronts: front " + f.name + " has a non-finite point");
    if (!f.points.empty()) used.push_back(&f);
  }
  FrontComparison out;
  out.fronts = used.size();
  if (used.size() < 2) return out;

  // Step 2: each front's x range; the second smallest minimum and the second largest maximum.
  std::vector<std::pair<double, std::size_t>> mins;  // (min x, position in `used`)
  std::vector<double> maxs;
  for (std::size_t i = 0; i < used.size(); ++i) {
    double lo = used[i]->points.front()[0], hi = lo;
    for (const auto& p : used[i]->points) {
      lo = std::min(lo, p[0]);
      hi = std::max(hi, p[0]);
    }
    mins.emplace_back(lo, i);
    maxs.push_back(hi);
  }
  // Stable: of two fronts starting at the same x, the one listed first is "alone" below lo.
  std::stable_sort(mins.begin(), mins.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::sort(maxs.begin(), maxs.end());
  out.lo = mins[1].first;
  out.hi = maxs[maxs.size() - 2];
  if (mins[0].first < out.lo) {
    out.alone = used[mins[0].second]->name;
    out.alone_from = mins[0].first;
  }

  // Step 3: percentiles of the points' x within the overlap.
  std::vector<double> xs;
  for (const NamedFront* f : used)
    for (const auto& p : f->points)
      if (p[0] >= out.lo && p[0] <= out.hi) xs.push_back(p[0]);
  std::sort(xs.begin(), xs.end());
  std::vector<double> levels;
  if (xs.empty()) {
    levels.push_back(out.lo);
  } else {
    for (double p : percentiles) {
      const double h = static_cast<double>(xs.size() - 1) * p / 100.0;
      const auto k = static_cast<std::size_t>(std::floor(h));
      const double v = k + 1 < xs.size() ? xs[k] + (h - static_cast<double>(k)) * (xs[k + 1] - xs[k]) : xs[k];
      levels.push_back(v);
    }
    std::sort(levels.begin(), levels.end());
    levels.erase(std::unique(levels.begin(), levels.end()), levels.end());
  }

  // Step 4: the leader and the runner-up at each level.
  for (double level : levels) {
    std::vector<std::pair<double, const NamedFront*>> costs;
    for (const NamedFront* f : used)
      if (const auto c = front_cost_at(f->points, level)) costs.emplace_back(*c, f);
    if (costs.size() < 2) continue;  // cannot happen for level >= lo; kept for safety of rounding
    std::stable_sort(costs.begin(), costs.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    FrontLead lead;
    lead.level = level;
    lead.leader = costs[0].second->name;
    lead.leader_y = costs[0].first;
    lead.runner_up = costs[1].second->name;
    lead.runner_up_y = costs[1].first;
    lead.reaching = costs.size();
    out.leads.push_back(std::move(lead));
  }
  return out;
}

}  // namespace quadtune
