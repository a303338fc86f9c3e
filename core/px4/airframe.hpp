#pragma once
// The vehicle PX4 flies: a quadrotor described by what a thrust stand, a scale and a swing test
// measure (docs/px4.md#your-airframe). This is the plant's truth; what PX4 believes of the
// geometry is its own CA_ROTOR* parameters (px4/parameters.hpp), which may differ.
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace quadtune::schema {
template <class S>
struct Schema;
}

namespace quadtune::px4 {

struct Rotor {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< hub from the CG, body FRD [m]
  int spin = 1;  ///< +1: turns counter-clockwise seen from above (gz "ccw"), -1: clockwise
};

/// Defaults are PX4's Gazebo x500 (PX4-gazebo-models x500, docs/px4.md#the-x500).
struct Airframe {
  double mass = 2.0643076923076924;          ///< [kg]
  double Ixx = 0.023890943082731698;         ///< [kg m^2] about body x (FRD)
  double Iyy = 0.023890943082731698;         ///< [kg m^2]
  double Izz = 0.043999953714003948;         ///< [kg m^2]
  std::array<Rotor, 4> rotors{{
      {{0.174, 0.174, -0.05813087}, 1},
      {{-0.174, -0.174, -0.05813087}, 1},
      {{0.174, -0.174, -0.05813087}, -1},
      {{-0.174, 0.174, -0.05813087}, -1},
  }};  ///< PX4 motor i+1 drives rotor i
  double k_T = 8.54858e-06;        ///< thrust coefficient, T = k_T Omega^2 [N/(rad/s)^2]
  double k_m = 0.016;              ///< moment constant, yaw torque = k_m T [m]
  double omega_max = 1000.0;       ///< rotor speed command limit [rad/s]
  double tau_up = 0.0125;          ///< rotor time constant spinning up [s]
  double tau_down = 0.025;         ///< rotor time constant spinning down [s]
  double esc_min = 150.0;          ///< rotor speed at command 0 [rad/s] (SIM_GZ_EC_MIN on gz)
  double esc_max = 1000.0;         ///< rotor speed at command 1 [rad/s] (SIM_GZ_EC_MAX on gz)
  double c_d = 8.06428e-05;        ///< rotor drag coefficient [N/(rad/s)/(m/s)]
  double c_r = 1e-06;              ///< rolling moment coefficient [N m/(rad/s)/(m/s)]
  double K_t = 0.010379670201645347;  ///< motor torque constant [N m/A]: 60/(2 pi 920), a KV 920 motor (assumed)
  double R_a = 0.1;                ///< motor winding resistance [ohm] (assumed)

  [[nodiscard]] Eigen::Vector3d inertia() const { return {Ixx, Iyy, Izz}; }

  /// Empty when the vehicle is physical and flyable; otherwise the first violation,
  /// "airframe.<key> = <value>: must be ..." (airframe_schema()).
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// PX4's CONSTANTS_ONE_G [m/s^2]: the plant's gravity and the one the lift check uses.
inline constexpr double px4_gravity = 9.80665;

/// The rotor speed at which the four rotors carry the weight, sqrt(m g / (4 k_T)) [rad/s].
[[nodiscard]] double hover_rotor_speed(const Airframe& a);
/// The mean distance of the hubs from the CG in the body x-y plane [m] (the "arm" of a listing).
[[nodiscard]] double arm_length(const Airframe& a);

/// The [airframe] table's scalar keys (named as the struct's fields), their units and docs,
/// and the rules across fields: esc_max > esc_min, each rotor (rotor_schema(), named
/// "rotors[i].<key>"), the four rotors lifting the weight, and a rotor geometry that controls
/// roll, pitch and yaw. `preset` and `rotors` are listed as keys the table reader handles.
[[nodiscard]] const schema::Schema<Airframe>& airframe_schema();
/// One `[[airframe.rotors]]` entry: `position = [x, y, z]` and `spin = 1 | -1`.
[[nodiscard]] const schema::Schema<Rotor>& rotor_schema();

/// The 4x4 map from the squared rotor speeds to (roll torque, pitch torque, yaw torque, thrust)
/// in body FRD [N m/(rad/s)^2 for the torques, N/(rad/s)^2 for the thrust]; the geometry controls
/// the vehicle when it is invertible.
[[nodiscard]] Eigen::Matrix4d rotor_effectiveness(const Airframe& a);

/// A named airframe a job starts from (`preset = "x500"`).
struct AirframePreset {
  std::string_view name;         ///< canonical spelling
  std::string_view description;  ///< one line: the vehicle and where its numbers come from
  Airframe airframe;
};

/// Every preset, in listing order.
[[nodiscard]] const std::vector<AirframePreset>& airframe_presets();
/// The preset named `name` (ASCII case ignored, as every name a user writes); nullopt otherwise.
[[nodiscard]] std::optional<Airframe> airframe_preset(std::string_view name);
/// `"x500"`: the preset names as an error message lists them.
[[nodiscard]] std::string airframe_preset_names();

}  // namespace quadtune::px4
