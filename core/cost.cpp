#include "core/cost.hpp"

#include "core/enums.hpp"
#include "core/schema.hpp"

#include <cmath>

namespace quadtune {

const schema::Schema<CostOptions>& cost_options_schema() {
  using namespace schema;
  using C = CostOptions;
  static const Schema<C> s{
      "cost",
      {
          number("w_tracking", &C::w_tracking, non_negative(), "", "weight of the tracking term"),
          number("w_mechanical", &C::w_mechanical, non_negative(), "1/W",
                 "weight of the RMS mechanical power"),
          number("w_electrical", &C::w_electrical, non_negative(), "1/W",
                 "weight of the mean electrical power"),
          enumeration("electrical", &C::electrical, &electrical_term_table,
                      "the electrical term: the paper's, or above the hover power")
              .in_json(Json::Always),
          enumeration("objective", &C::objective, &objective_table, "what the tuner minimises")
              .in_json(Json::Always),
      },
      [](const C& c, const Schema<C>&) -> std::optional<Violation> {
        if (c.w_tracking + c.w_mechanical + c.w_electrical <= 0.0)
          return Violation{"", "cost: all three weights are zero: at least one must be positive"};
        return std::nullopt;
      }};
  return s;
}

std::optional<std::string> CostOptions::validate() const { return cost_options_schema().validate(*this); }


std::string_view electrical_term_name(ElectricalTerm e) { return electrical_term_table().name(e); }

std::string_view objective_name(Objective o) { return objective_table().name(o); }

}  // namespace quadtune
