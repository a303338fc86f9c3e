#include "core/integrators/integrator.hpp"

#include "core/enums.hpp"

namespace quadtune {

std::optional<IntegratorMethod> parse_integrator(std::string_view name) {
  return integrator_table().parse(name);
}

std::string_view integrator_name(IntegratorMethod m) { return integrator_table().name(m); }

}  // namespace quadtune
