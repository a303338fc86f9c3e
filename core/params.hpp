#pragma once
// Vehicle parameters: Table 1 of Miranda-Colorado & Aguilar (2019) plus the assumptions
// docs/model.md#2-plant adds (b, L, w_max; c_v read as viscous friction). See docs/model.md.
#include <optional>
#include <string>

#include "core/types.hpp"

namespace quadtune {

namespace schema {
template <class S>
struct Schema;
}

/// T is double for one vehicle, Lanes<W> for W of them (the lane path, core/lanes.hpp).
template <class T>
struct QuadParamsOf {
  T m = 0.285;        ///< mass [kg]
  T g = 9.807;        ///< gravity [m/s^2]
  T Ixx = 5.136e-3;   ///< inertia about b1 [kg m^2]
  T Iyy = 5.136e-3;   ///< inertia about b2 [kg m^2]
  T Izz = 5.136e-3;   ///< inertia about b3 [kg m^2]
  T I_r = 6e-5;       ///< rotor inertia [kg m^2]
  T b = 3.13e-5;      ///< thrust coefficient [N s^2]   [assumption: OS4]
  T d = 7.5e-7;       ///< drag-torque coefficient [N m s^2] (paper: kd)
  T L = 0.232;        ///< arm length [m]   [assumption: OS4]
  T k_m = 4.3e-3;     ///< motor torque constant [N m/A]
  T c_v = 1e-9;       ///< viscous rotor friction [N m s] (paper: ki) [assumption]
  T R_a = 0.67;       ///< armature resistance [ohm]
  T w_max = 340.0;    ///< rotor speed limit [rad/s]   [assumption]
  T k1e = 0.13;       ///< translational drag [N s/m]
  T k2e = 0.03;       ///< rotational drag about b1 [N m s]
  T k3e = 0.03;       ///< rotational drag about b2 [N m s]
  T k4e = 0.005;      ///< rotational drag about b3 [N m s]

  Mat3Of<T> inertia() const { return Vec3Of<T>(Ixx, Iyy, Izz).asDiagonal(); }

  /// Empty when every field is physical; otherwise "vehicle.<field> = <value>: <what is
  /// wanted>" (quad_params_schema()).
  [[nodiscard]] std::optional<std::string> validate() const;

  /// The perturbed vehicle of docs/model.md#3-scenarios: m and the three inertias scaled by `factor`.
  [[nodiscard]] QuadParamsOf scaled_mass_inertia(double factor) const;
};
using QuadParams = QuadParamsOf<double>;
template <>
std::optional<std::string> QuadParams::validate() const;
template <>
QuadParams QuadParams::scaled_mass_inertia(double factor) const;

/// The [vehicle] table: every field, its unit, constraint and meaning.
[[nodiscard]] const schema::Schema<QuadParams>& quad_params_schema();

}  // namespace quadtune
