#include "core/cost.hpp"

#include <cmath>
#include <sstream>

namespace quadtune {

std::optional<std::string> CostOptions::validate() const {
  const struct { const char* name; double v; } w[] = {
      {"w_tracking", w_tracking}, {"w_mechanical", w_mechanical}, {"w_electrical", w_electrical}};
  for (const auto& x : w) {
    if (!std::isfinite(x.v) || x.v < 0.0) {
      std::ostringstream os;
      os << "cost." << x.name << " = " << x.v << ": must be a finite number >= 0";
      return os.str();
    }
  }
  if (w_tracking + w_mechanical + w_electrical <= 0.0)
    return "cost: all three weights are zero: at least one must be positive";
  return std::nullopt;
}

CostTerms cost_terms(const CostOptions& o, const CostIntegrals& I, double t, double Ts,
                     double pe_hover) {
  CostTerms c;
  c.tracking = I.tracking / Ts;
  c.mechanical = std::sqrt(std::max(I.pm_sq, 0.0) / Ts);
  c.electrical = I.pe / Ts;
  if (o.electrical == ElectricalTerm::AboveHover) c.electrical -= pe_hover * t / Ts;
  c.L = o.w_tracking * c.tracking + o.w_mechanical * c.mechanical + o.w_electrical * c.electrical;
  return c;
}

std::string_view electrical_term_name(ElectricalTerm e) {
  return e == ElectricalTerm::Absolute ? "absolute" : "above_hover";
}

std::optional<ElectricalTerm> parse_electrical_term(std::string_view s) {
  if (s == "absolute") return ElectricalTerm::Absolute;
  if (s == "above_hover") return ElectricalTerm::AboveHover;
  return std::nullopt;
}

std::string_view objective_name(Objective o) { return o == Objective::L ? "L" : "L_rms"; }

std::optional<Objective> parse_objective(std::string_view s) {
  if (s == "L") return Objective::L;
  if (s == "L_rms") return Objective::L_rms;
  return std::nullopt;
}

}  // namespace quadtune
