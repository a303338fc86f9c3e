#pragma once
// The objectives a Pareto job can set against each other ([objective] mode = "pareto",
// docs/pareto.md): the terms of the paper's cost L that every run already computes
// (core/cost.hpp), unweighted, and L itself. The electrical term follows [cost] electrical:
// "above_hover" subtracts the nominal hover power so that it does not swamp the trade-off.
#include <string>
#include <vector>

#include "core/cost.hpp"
#include "core/enum_table.hpp"

namespace quadtune {

enum class ObjectiveMode {
  Single,  ///< one number, the aggregate of L (or L_rms): every optimizer but the Pareto ones
  Pareto,  ///< two or more objectives: a front of non-dominated gain sets
};
[[nodiscard]] const EnumTable<ObjectiveMode>& objective_mode_table();

enum class ObjectiveTerm {
  Tracking,    ///< (1/Ts) int t ||r~|| dt
  Mechanical,  ///< sqrt((1/Ts) int Pm^2 dt) [W]
  Electrical,  ///< (1/Ts) int Pe dt, or above hover [W]
  L,           ///< the weighted sum of the three ([cost] weights)
};
[[nodiscard]] const EnumTable<ObjectiveTerm>& objective_term_table();
/// "tracking", "mechanical", "electrical", "L".
[[nodiscard]] std::string objective_term_name(ObjectiveTerm t);
/// Its unit for axis labels and tables: "", "W", "W", "".
[[nodiscard]] const char* objective_term_unit(ObjectiveTerm t);

/// The term's value in a run's cost terms.
[[nodiscard]] inline double term_value(const CostTerms& c, ObjectiveTerm t) {
  switch (t) {
    case ObjectiveTerm::Tracking: return c.tracking;
    case ObjectiveTerm::Mechanical: return c.mechanical;
    case ObjectiveTerm::Electrical: return c.electrical;
    case ObjectiveTerm::L: return c.L;
  }
  return c.L;
}

}  // namespace quadtune
