#pragma once
// What every controller shares: the measurement it reads, the states it owns inside the
// simulation's ODE state, the options of the command filter and of the two guards of
// docs/controllers.md, and the output it returns. A controller is a plain type, built from its Gains
// struct and a ControllerContext (nominal model + options), with
//   ControllerOutput compute(const Measurement&, const Reference&, const ControllerState&) const;
//   ControllerOutput compute(const Measurement&, const Reference&, const ControllerState&,
//                            const EulerTrig& trig_of_y_eta) const;
// the second for a caller that already has sin/cos of the measured attitude (the simulation
// has them from the true attitude whenever there is no measurement noise); both give the
// same output.
#include <optional>
#include <string>

#include "core/params.hpp"
#include "core/lanes.hpp"
#include "core/types.hpp"
#include "trajgen/reference.hpp"

namespace quadtune {

namespace schema {
template <class S>
struct Schema;
}

/// What the controller sees (docs/model.md#4-simulation): noisy pose, true velocity and body rates;
/// eta_dot = W(eta_true)^-1 zeta computed by the simulation from the true attitude.
/// T is double for one simulation, Lanes<W> for W in lockstep (core/lanes.hpp).
template <class T>
struct MeasurementOf {
  Vec3Of<T> r_I = Vec3Of<T>::Zero();
  Vec3Of<T> v_I = Vec3Of<T>::Zero();
  Vec3Of<T> eta = Vec3Of<T>::Zero();
  Vec3Of<T> zeta_B = Vec3Of<T>::Zero();
  Vec3Of<T> eta_dot = Vec3Of<T>::Zero();
};
using Measurement = MeasurementOf<double>;

/// Controller states that live in the ODE state vector.
template <class T>
struct ControllerStateOf {
  Vec3Of<T> xi = Vec3Of<T>::Zero();        ///< position integrators, dxi/dt = r_d - r [m s]
  Vec3Of<T> xi_eta = Vec3Of<T>::Zero();    ///< attitude integrators, d/dt = eta_d - eta [rad s] (MC, SC)
  Vec2Of<T> att_d = Vec2Of<T>::Zero();     ///< command-filter outputs (phi_d, theta_d) [rad]
  Vec2Of<T> att_d_dot = Vec2Of<T>::Zero(); ///< their rates [rad/s]
};
using ControllerState = ControllerStateOf<double>;

/// Options shared by all controllers [assumption: docs/controllers.md].
struct ControllerOptions {
  double filter_wn = 100.0;          ///< command-filter natural frequency [rad/s]
  bool thrust_floor = true;          ///< clamp the vertical command at f_min
  double thrust_floor_factor = 0.05; ///< f_min = factor * m^ g
  bool tilt_limit = true;            ///< saturate |phi_d|, |theta_d|
  double tilt_max = 1.0;             ///< [rad]
  double sign_boundary = 0.0;        ///< SC: 0 = true sign(); > 0 = boundary-layer width

  /// "controller.options.<field> = <value>: ..." (controller_options_schema()).
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// The [controller.options] table.
[[nodiscard]] const schema::Schema<ControllerOptions>& controller_options_schema();

/// The model a controller believes in (nominal parameters: m^, I^, g) and its options.
struct ControllerContext {
  QuadParams nominal;
  ControllerOptions options;
};

template <class T>
struct ControllerOutputOf {
  WrenchOf<T> command;                        ///< commanded thrust and body torques
  Vec2Of<T> att_cmd = Vec2Of<T>::Zero();      ///< outer-loop (phi_d, theta_d) after the tilt limit
  Vec2Of<T> att_d_ddot = Vec2Of<T>::Zero();   ///< command-filter accelerations (ODE derivative)
  Vec3Of<T> xi_dot = Vec3Of<T>::Zero();       ///< derivative of ControllerState::xi
  Vec3Of<T> xi_eta_dot = Vec3Of<T>::Zero();   ///< derivative of ControllerState::xi_eta
  MaskOf<T> thrust_floor_active{};            ///< the vertical-command floor acted
  MaskOf<T> tilt_limit_active{};              ///< the tilt limit acted
};
using ControllerOutput = ControllerOutputOf<double>;

}  // namespace quadtune
