#include "core/params.hpp"

#include "core/schema.hpp"

namespace quadtune {

const schema::Schema<QuadParams>& quad_params_schema() {
  using namespace schema;
  using P = QuadParams;
  static const Schema<P> s{
      "vehicle",
      {
          number("m", &P::m, positive(), "kg", "mass"),
          number("g", &P::g, positive(), "m/s^2", "gravity"),
          number("Ixx", &P::Ixx, positive(), "kg m^2", "inertia about b1"),
          number("Iyy", &P::Iyy, positive(), "kg m^2", "inertia about b2"),
          number("Izz", &P::Izz, positive(), "kg m^2", "inertia about b3"),
          number("I_r", &P::I_r, non_negative(), "kg m^2", "rotor inertia"),
          number("b", &P::b, positive(), "N s^2", "thrust coefficient"),
          number("d", &P::d, positive(), "N m s^2", "drag-torque coefficient (paper: kd)"),
          number("L", &P::L, positive(), "m", "arm length"),
          number("k_m", &P::k_m, positive(), "N m/A", "motor torque constant"),
          number("c_v", &P::c_v, non_negative(), "N m s", "viscous rotor friction (paper: ki)"),
          number("R_a", &P::R_a, non_negative(), "ohm", "armature resistance"),
          number("w_max", &P::w_max, positive(), "rad/s", "rotor speed limit"),
          number("k1e", &P::k1e, non_negative(), "N s/m", "translational drag"),
          number("k2e", &P::k2e, non_negative(), "N m s", "rotational drag about b1"),
          number("k3e", &P::k3e, non_negative(), "N m s", "rotational drag about b2"),
          number("k4e", &P::k4e, non_negative(), "N m s", "rotational drag about b3"),
      },
      [](const P& p, const Schema<P>& sc) -> std::optional<Violation> {
        // Hover must be reachable, or no controller can fly the vehicle.
        if (4.0 * p.b * p.w_max * p.w_max <= p.m * p.g)
          return sc.violation(p, "w_max",
                              "the four rotors at full speed give " +
                                  format_number(4.0 * p.b * p.w_max * p.w_max) +
                                  " N, less than the weight " + format_number(p.m * p.g) + " N");
        return std::nullopt;
      }};
  return s;
}

template <>
std::optional<std::string> QuadParams::validate() const { return quad_params_schema().validate(*this); }

template <>
QuadParams QuadParams::scaled_mass_inertia(double factor) const {
  QuadParams p = *this;
  p.m *= factor;
  p.Ixx *= factor;
  p.Iyy *= factor;
  p.Izz *= factor;
  return p;
}

}  // namespace quadtune
