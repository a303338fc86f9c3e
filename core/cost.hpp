#pragma once
// The paper's cost index (eq. 54, docs/model.md#5-cost):
//   L = (1/Ts) int_0^Ts t ||r~|| dt + sqrt((1/Ts) int_0^Ts Pm^2 dt) + (1/Ts) int_0^Ts Pe dt
// with Pm = (R e_z F) . v + tau . zeta and Pe = sum_k R_a i_k^2. The three integrals are
// states of the simulation's ODE; this file turns them into the index and its terms.
#include <optional>
#include <string>
#include <string_view>

#include "core/lanes.hpp"

namespace quadtune {

namespace schema {
template <class S>
struct Schema;
}

enum class ElectricalTerm {
  Absolute,    ///< (1/Ts) int Pe dt, the paper's term
  AboveHover,  ///< (1/Ts) int (Pe - Pe_hover) dt, Pe_hover of the nominal vehicle
};

enum class Objective { L, L_rms };

struct CostOptions {
  double w_tracking = 1.0;    ///< weight of the tracking term [1/m... as the paper: unitless]
  double w_mechanical = 1.0;  ///< weight of the RMS mechanical power [1/W]
  double w_electrical = 1.0;  ///< weight of the mean electrical power [1/W]
  ElectricalTerm electrical = ElectricalTerm::Absolute;
  Objective objective = Objective::L;  ///< what the tuner minimises

  /// "cost.<field> = <value>: ..." (cost_options_schema()).
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// The [cost] table.
[[nodiscard]] const schema::Schema<CostOptions>& cost_options_schema();

/// The running integrals at some time t (all from 0 to t).
/// T is double, or Lanes<W> for W runs (core/lanes.hpp).
template <class T>
struct CostIntegralsOf {
  T tracking = 0.0;  ///< int t ||r~|| dt [m s^2]
  T pm_sq = 0.0;     ///< int Pm^2 dt [W^2 s]
  T pe = 0.0;        ///< int Pe dt [J]
};
using CostIntegrals = CostIntegralsOf<double>;

template <class T>
struct CostTermsOf {
  T tracking = 0.0;    ///< (1/Ts) int t ||r~|| dt, unweighted
  T mechanical = 0.0;  ///< sqrt((1/Ts) int Pm^2 dt) [W], unweighted
  T electrical = 0.0;  ///< (1/Ts) int Pe dt or its above-hover form [W], unweighted
  T L = 0.0;           ///< weighted sum
};
using CostTerms = CostTermsOf<double>;

/// The running index L(t): integrals up to t, still divided by Ts, so L(Ts) = L.
/// Inline: the simulation scores every grid sample with it.
template <class T>
inline CostTermsOf<T> cost_terms(const CostOptions& o, const CostIntegralsOf<T>& I, double t,
                                 double Ts, double pe_hover) {
  CostTermsOf<T> c;
  c.tracking = I.tracking / Ts;
  c.mechanical = sqrt_of(max_of(I.pm_sq, T(0.0)) / Ts);
  c.electrical = I.pe / Ts;
  if (o.electrical == ElectricalTerm::AboveHover) c.electrical -= pe_hover * t / Ts;
  c.L = o.w_tracking * c.tracking + o.w_mechanical * c.mechanical + o.w_electrical * c.electrical;
  return c;
}

// Names for text; electrical_term_table() and objective_table() (core/enums.hpp) parse them.
std::string_view electrical_term_name(ElectricalTerm e);
std::string_view objective_name(Objective o);

}  // namespace quadtune
