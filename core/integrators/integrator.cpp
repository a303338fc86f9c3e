#include "core/integrators/integrator.hpp"

#include <algorithm>
#include <cctype>

namespace quadtune {

std::optional<IntegratorMethod> parse_integrator(std::string_view name) {
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == "bs3" || lower == "ode3") return IntegratorMethod::BS3;
  if (lower == "rk4") return IntegratorMethod::RK4;
  if (lower == "dp45" || lower == "dopri5") return IntegratorMethod::DP45;
  return std::nullopt;
}

std::string_view integrator_name(IntegratorMethod m) {
  switch (m) {
    case IntegratorMethod::BS3: return "bs3";
    case IntegratorMethod::RK4: return "rk4";
    case IntegratorMethod::DP45: return "dp45";
  }
  return "?";
}

}  // namespace quadtune
