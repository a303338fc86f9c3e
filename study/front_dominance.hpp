#pragma once
// Which of several two-objective fronts dominates where: the rule behind the sentences of the
// --pareto findings ("for a tracking error of X, controller Y needs Z W less than the next
// best"; docs/reproduce.md#the-powertracking-fronts). Both objectives are minimised; x is the
// one the user picks a level of (tracking), y the one paid for it (electrical power).
//
// A front *reaches* a level X when one of its points has x <= X; its cost at X is the lowest y
// among those points (the best the front offers to a user who asks for at most X).
//
//   1. Fronts without points take no part. With fewer than two left there is nothing to compare.
//   2. The overlap [lo, hi]: lo = the second smallest of the fronts' smallest x (from lo on, at
//      least two fronts reach), hi = the second largest of their largest x (beyond hi at most
//      one front still trades y for x; the others sit at their lowest y). Below lo only one
//      front reaches: it is named as the only one (`alone`), with its smallest x.
//   3. The levels: the percentiles (25, 50, 75 by default) of the x values of every front's
//      points that lie in [lo, hi], by linear interpolation between the sorted values (value
//      at position (n - 1) p / 100, counting from 0); equal levels are kept once. When no point
//      lies in [lo, hi] (hi < lo: the fronts' ranges barely meet), the one level lo.
//   4. At each level: every reaching front's cost; the lowest is the leader, the next lowest the
//      runner-up, and the leader's margin is the runner-up's cost minus its own (>= 0). Ties
//      go to the front listed first.
// The percentiles follow the points, not the axis: a front that runs far out in x with few
// points does not push the levels into a region only it reaches.
#include <array>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace quadtune {

inline constexpr std::array<double, 3> kDefaultPercentiles = {25.0, 50.0, 75.0};

struct NamedFront {
  std::string name;                            ///< e.g. "PC"
  std::vector<std::array<double, 2>> points;   ///< (x, y), any order; finite
};

struct FrontLead {
  double level = 0.0;          ///< X
  std::string leader;          ///< the front with the lowest cost at X
  double leader_y = 0.0;       ///< its cost: the lowest y among its points with x <= X
  std::string runner_up;       ///< the next lowest
  double runner_up_y = 0.0;
  std::size_t reaching = 0;    ///< how many fronts reach X (>= 2)
  [[nodiscard]] double margin() const { return runner_up_y - leader_y; }
};

struct FrontComparison {
  std::size_t fronts = 0;      ///< the fronts with points
  double lo = 0.0, hi = 0.0;   ///< the overlap (step 2); meaningful with fronts >= 2
  std::string alone;           ///< the one front reaching below lo (empty with fewer than two fronts)
  double alone_from = 0.0;     ///< its smallest x
  std::vector<FrontLead> leads;  ///< one per level, in increasing level
};

/// The lowest y among `points` with x <= level; nullopt when none is.
[[nodiscard]] std::optional<double> front_cost_at(const std::vector<std::array<double, 2>>& points, double level);

/// Steps 1 to 4 above. Throws std::invalid_argument for a percentile outside [0, 100] or a
/// non-finite coordinate.
[[nodiscard]] FrontComparison compare_fronts(std::span<const NamedFront> fronts,
                                             std::span<const double> percentiles = kDefaultPercentiles);

}  // namespace quadtune
