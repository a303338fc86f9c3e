#include "core/px4/airframe.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/SVD>

#include "core/enum_table.hpp"
#include "core/format.hpp"
#include "core/schema.hpp"

namespace quadtune::px4 {

namespace {

// A hub closer to the CG than this in x-y gives no useful roll or pitch torque; the bound is a
// typo guard (a position in mm, a missing coordinate), not a design rule.
constexpr double kMinHubDistance = 1e-3;  // [m]

// Below this reciprocal condition number of the scaled effectiveness, PX4's pseudo-inverse would
// turn a small torque demand into rotor speeds far beyond any limit: the geometry cannot control
// the vehicle. A real quadrotor's scaled matrix is near orthogonal (x500: 1).
constexpr double kMinConditionReciprocal = 1e-6;

double xy_distance(const Rotor& r) { return std::hypot(r.position.x(), r.position.y()); }

schema::Violation whole_table_violation(const schema::Schema<Airframe>& sc, std::string_view key,
                                        std::string what) {
  schema::Violation v{std::string(key), "", "", std::move(what)};
  v.message = v.named(sc.path(key));
  return v;
}

/// The effectiveness with its rows scaled to order one (roll and pitch by the arm, yaw by k_m,
/// the common k_T dropped), so that the condition number measures the geometry, not the units.
Eigen::Matrix4d scaled_effectiveness(const Airframe& a) {
  Eigen::Matrix4d B = rotor_effectiveness(a) / a.k_T;
  const double arm = arm_length(a);
  B.row(0) /= arm;
  B.row(1) /= arm;
  B.row(2) /= a.k_m;
  return B;
}

std::optional<schema::Violation> airframe_rules(const Airframe& a, const schema::Schema<Airframe>& sc) {
  if (!(a.esc_max > a.esc_min))
    return sc.violation(a, "esc_max",
                        "must be > esc_min = " + format_number(a.esc_min) +
                            " (command 1 must spin the rotor faster than command 0)");
  for (std::size_t i = 0; i < a.rotors.size(); ++i) {
    if (auto v = rotor_schema().first_violation(a.rotors[i])) {
      const std::string key = "rotors[" + std::to_string(i) + "]." + v->key;
      v->key = key;
      v->message = v->named(sc.path(key));
      return v;
    }
  }
  if (a.k_m == 0.0)
    return sc.violation(a, "k_m",
                        "must be > 0 for the rotors to control yaw (a rotor's yaw torque is k_m "
                        "times its thrust)");
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(scaled_effectiveness(a));
  const auto& s = svd.singularValues();
  if (!(s(3) >= kMinConditionReciprocal * s(0)))
    return whole_table_violation(
        sc, "rotors",
        "the four rotors cannot control roll, pitch and yaw independently: the map from the "
        "squared rotor speeds to (roll, pitch, yaw torque, thrust) is singular; place the rotors "
        "around the CG, not on one line, with spin = 1 on one diagonal and spin = -1 on the other");
  // Hover must be reachable at the slower of the two speed limits, or nothing can fly it.
  const double top = std::min(a.omega_max, a.esc_max);
  const double lift = 4.0 * a.k_T * top * top;
  const double weight = a.mass * px4_gravity;
  if (!(lift > weight))
    return sc.violation(a, a.omega_max <= a.esc_max ? "omega_max" : "esc_max",
                        "the four rotors at full speed (" + format_number(top) + " rad/s) give " +
                            format_number(lift) + " N, not more than the weight " +
                            format_number(weight) + " N; raise k_T or the top speed, or lower mass");
  return std::nullopt;
}

std::optional<schema::Violation> rotor_rules(const Rotor& r, const schema::Schema<Rotor>& sc) {
  if (r.spin != 1 && r.spin != -1)
    return sc.violation(r, "spin", "must be 1 (counter-clockwise seen from above) or -1 (clockwise)");
  if (!(xy_distance(r) >= kMinHubDistance))
    return sc.violation(r, "position",
                        "must be at least " + format_number(kMinHubDistance) +
                            " m from the CG in x-y (a hub at the CG gives no roll or pitch torque)");
  return std::nullopt;
}

}  // namespace

std::optional<std::string> Airframe::validate() const { return airframe_schema().validate(*this); }

double hover_rotor_speed(const Airframe& a) { return std::sqrt(a.mass * px4_gravity / (4.0 * a.k_T)); }

double arm_length(const Airframe& a) {
  double sum = 0.0;
  for (const Rotor& r : a.rotors) sum += xy_distance(r);
  return sum / static_cast<double>(a.rotors.size());
}

Eigen::Matrix4d rotor_effectiveness(const Airframe& a) {
  // Rotor i's thrust k_T W_i^2 along -z_B at r_i gives the torque r_i x (0, 0, -T_i) =
  // (-y_i T_i, x_i T_i, 0), and its drag torque s_i k_m T_i about z_B.
  Eigen::Matrix4d B;
  for (int i = 0; i < 4; ++i) {
    const Rotor& r = a.rotors[static_cast<std::size_t>(i)];
    B.col(i) << -r.position.y(), r.position.x(), r.spin * a.k_m, 1.0;
  }
  return a.k_T * B;
}

const schema::Schema<Rotor>& rotor_schema() {
  using namespace schema;
  using R = Rotor;
  static const Schema<R> s{
      "airframe.rotors[i]",
      {
          vector3<R>("position", member(&R::position), finite_number(), "m",
                     "hub from the CG, body FRD (x forward, y right, z down)")
              .docs("", "three finite numbers, at least 0.001 m from the CG in x-y")
              .mandatory(),
          integer<R, int>("spin", &R::spin, finite_number(),
                          "1: turns counter-clockwise seen from above, -1: clockwise")
              .docs("", "1 or -1")
              .mandatory(),
      },
      rotor_rules};
  return s;
}

const schema::Schema<Airframe>& airframe_schema() {
  using namespace schema;
  using A = Airframe;
  static const Schema<A> s{
      "airframe",
      {
          custom<A>("preset", "string", "required", "`quadtune airframes` lists them", "",
                    "the airframe every key not written here comes from")
              .mandatory(),
          number("mass", &A::mass, positive(), "kg", "mass"),
          number("Ixx", &A::Ixx, positive(), "kg m^2", "inertia about body x (forward)"),
          number("Iyy", &A::Iyy, positive(), "kg m^2", "inertia about body y (right)"),
          number("Izz", &A::Izz, positive(), "kg m^2", "inertia about body z (down)"),
          number("k_T", &A::k_T, positive(), "N/(rad/s)^2", "thrust coefficient, T = k_T Omega^2"),
          number("k_m", &A::k_m, non_negative(), "m", "moment constant, yaw torque = k_m T"),
          number("omega_max", &A::omega_max, positive(), "rad/s", "rotor speed command limit"),
          number("tau_up", &A::tau_up, positive(), "s", "rotor time constant spinning up"),
          number("tau_down", &A::tau_down, positive(), "s", "rotor time constant spinning down"),
          number("esc_min", &A::esc_min, non_negative(), "rad/s",
                 "rotor speed at command 0 (SIM_GZ_EC_MIN on gz)"),
          number("esc_max", &A::esc_max, positive(), "rad/s",
                 "rotor speed at command 1 (SIM_GZ_EC_MAX on gz); > esc_min"),
          number("c_d", &A::c_d, non_negative(), "N/(rad/s)/(m/s)", "rotor drag coefficient"),
          number("c_r", &A::c_r, non_negative(), "N m/(rad/s)/(m/s)", "rolling moment coefficient"),
          number("K_t", &A::K_t, positive(), "N m/A", "motor torque constant, 60/(2 pi KV)"),
          number("R_a", &A::R_a, non_negative(), "ohm", "motor winding resistance"),
          custom<A>("rotors", "array of 4 tables", "the preset's",
                    "exactly 4 `[[airframe.rotors]]`, each `position = [x, y, z]`, `spin = 1` or `-1`",
                    "m", "the rotors; PX4 motor i+1 drives entry i"),
      },
      airframe_rules};
  return s;
}

const std::vector<AirframePreset>& airframe_presets() {
  static const std::vector<AirframePreset> presets{
      {"x500",
       "PX4's Gazebo x500 (PX4-gazebo-models models/x500, x500_base): 2.06 kg, 0.25 m arms; "
       "KV 920 motor, 0.1 ohm assumed",
       Airframe{}},
  };
  return presets;
}

std::optional<Airframe> airframe_preset(std::string_view name) {
  for (const AirframePreset& p : airframe_presets())
    if (equal_ignoring_case(name, p.name)) return p.airframe;
  return std::nullopt;
}

std::string airframe_preset_names() {
  std::string s;
  const auto& presets = airframe_presets();
  for (std::size_t i = 0; i < presets.size(); ++i) {
    if (i > 0) s += i + 1 == presets.size() ? " or " : ", ";
    s += "\"" + std::string(presets[i].name) + "\"";
  }
  return s;
}

}  // namespace quadtune::px4
