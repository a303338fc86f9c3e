#pragma once
// Theorem 1 of Miranda-Colorado & Aguilar (2019): sufficient gain conditions for PC, the
// legible ones (docs/controllers.md). With e1, e2, e3 > 0 and m the vehicle mass:
//   (41) min(Kp) > max{ m (e1 + e2^2) - e2 min(Kd),  (e1 max(Kd) + max(Ki)) / e2,
//                       m e1 - e2 min(Ki) / e1 }
//   (42) min(Kd) > max{ m e1 / e2 - min(Kp) / e2 + n_num / n_den + m e2,  m e2 }
//          n_num = (e1 max(Kd) + max(Ki) + m e1 e2)^2
//          n_den = e2 (e1 min(Kp) + e2 min(Ki) - m e1^2)
//   (43) min(K) > e3 / (4 min(Lambda))
// When n_den <= 0 the first bound of (42) is not defined (the theorem needs n_den > 0):
// its right-hand side is reported as +inf and the condition as not met.
#include <optional>
#include <string>
#include <vector>

#include "core/controllers/pc_controller.hpp"

namespace quadtune {

struct Theorem1Options {
  double epsilon1 = 1.0;  ///< e1 (the paper's example), > 0
  double epsilon2 = 2.0;  ///< e2, > 0
  double epsilon3 = 1.0;  ///< e3, > 0

  /// "theorem1.epsilon2 = 0: must be a finite number > 0", or nullopt.
  [[nodiscard]] std::optional<std::string> validate() const;
};

struct Theorem1Condition {
  std::string id;       ///< "41", "42", "43"
  std::string formula;  ///< the inequality, as above
  double lhs = 0.0;     ///< its left-hand side for the gain set
  double rhs = 0.0;     ///< its right-hand side (+inf when undefined)
  bool met = false;     ///< lhs > rhs
};

/// The three conditions in order (41), (42), (43). Throws std::invalid_argument when the
/// options are invalid or mass is not a finite number > 0.
std::vector<Theorem1Condition> check_theorem1(const PcGains& gains, double mass,
                                              const Theorem1Options& options = {});

/// True when every condition is met.
bool theorem1_met(const std::vector<Theorem1Condition>& conditions);

}  // namespace quadtune
