#include "tuner/pareto/objective_terms.hpp"

namespace quadtune {

const EnumTable<ObjectiveMode>& objective_mode_table() {
  static const EnumTable<ObjectiveMode> t({
      {ObjectiveMode::Single, "single", "one number: the aggregate of the run objective"},
      {ObjectiveMode::Pareto, "pareto", "a front over `objectives` (docs/pareto.md)"},
  });
  return t;
}

const EnumTable<ObjectiveTerm>& objective_term_table() {
  static const EnumTable<ObjectiveTerm> t({
      {ObjectiveTerm::Tracking, "tracking", "(1/Ts) int t ||r~|| dt, unweighted"},
      {ObjectiveTerm::Mechanical, "mechanical", "RMS mechanical power [W], unweighted"},
      {ObjectiveTerm::Electrical, "electrical",
       "mean electrical power [W], unweighted; above hover with [cost] electrical = \"above_hover\""},
      {ObjectiveTerm::L, "L", "the paper's cost L with the [cost] weights"},
  });
  return t;
}

std::string objective_term_name(ObjectiveTerm t) { return std::string(objective_term_table().name(t)); }

const char* objective_term_unit(ObjectiveTerm t) {
  return t == ObjectiveTerm::Mechanical || t == ObjectiveTerm::Electrical ? "W" : "";
}

}  // namespace quadtune
