#include "core/params.hpp"

#include <cmath>
#include <sstream>

namespace quadtune {

namespace {
std::optional<std::string> require(const char* name, double value, bool ok, const char* want) {
  if (ok && std::isfinite(value)) return std::nullopt;
  std::ostringstream os;
  os << "params." << name << " = " << value << ": " << want;
  return os.str();
}
}  // namespace

std::optional<std::string> QuadParams::validate() const {
  struct Field { const char* name; double value; bool allow_zero; };
  const Field fields[] = {
      {"m", m, false},     {"g", g, false},       {"Ixx", Ixx, false}, {"Iyy", Iyy, false},
      {"Izz", Izz, false}, {"I_r", I_r, true},    {"b", b, false},     {"d", d, false},
      {"L", L, false},     {"k_m", k_m, false},   {"c_v", c_v, true},  {"R_a", R_a, true},
      {"w_max", w_max, false}, {"k1e", k1e, true}, {"k2e", k2e, true}, {"k3e", k3e, true},
      {"k4e", k4e, true},
  };
  for (const Field& f : fields) {
    const bool ok = f.allow_zero ? f.value >= 0.0 : f.value > 0.0;
    if (auto err = require(f.name, f.value, ok, f.allow_zero ? "must be finite and >= 0"
                                                              : "must be finite and > 0"))
      return err;
  }
  // Hover must be reachable, or no controller can fly the vehicle.
  if (4.0 * b * w_max * w_max <= m * g) {
    std::ostringstream os;
    os << "params.w_max = " << w_max << ": the four rotors at full speed give "
       << 4.0 * b * w_max * w_max << " N, less than the weight " << m * g << " N";
    return os.str();
  }
  return std::nullopt;
}

QuadParams QuadParams::scaled_mass_inertia(double factor) const {
  QuadParams p = *this;
  p.m *= factor;
  p.Ixx *= factor;
  p.Iyy *= factor;
  p.Izz *= factor;
  return p;
}

}  // namespace quadtune
