#include "core/integrators/integrator.hpp"

#include "core/enums.hpp"

namespace quadtune {

std::string_view integrator_name(IntegratorMethod m) { return integrator_table().name(m); }

}  // namespace quadtune
