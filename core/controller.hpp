#pragma once
// What every controller shares: the measurement it reads, the states it owns inside the
// simulation's ODE state, the options of the command filter and of the two guards of
// SPEC §4, and the output it returns. A controller is a plain type, built from its Gains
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
#include "core/types.hpp"
#include "trajgen/reference.hpp"

namespace quadtune {

namespace schema {
template <class S>
struct Schema;
}

/// What the controller sees (SPEC §6): noisy pose, true velocity and body rates;
/// eta_dot = W(eta_true)^-1 zeta computed by the simulation from the true attitude.
struct Measurement {
  Vec3 r_I = Vec3::Zero();
  Vec3 v_I = Vec3::Zero();
  Vec3 eta = Vec3::Zero();
  Vec3 zeta_B = Vec3::Zero();
  Vec3 eta_dot = Vec3::Zero();
};

/// Controller states that live in the ODE state vector.
struct ControllerState {
  Vec3 xi = Vec3::Zero();       ///< position integrators, dxi/dt = r_d - r [m s]
  Vec3 xi_eta = Vec3::Zero();   ///< attitude integrators, d/dt = eta_d - eta [rad s] (MC, SC)
  Vec2 att_d = Vec2::Zero();    ///< command-filter outputs (phi_d, theta_d) [rad]
  Vec2 att_d_dot = Vec2::Zero();///< their rates [rad/s]
};

/// Options shared by all controllers [assumption: SPEC §4].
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

struct ControllerOutput {
  Wrench command;                   ///< commanded thrust and body torques
  Vec2 att_cmd = Vec2::Zero();      ///< outer-loop (phi_d, theta_d) after the tilt limit
  Vec2 att_d_ddot = Vec2::Zero();   ///< command-filter accelerations (ODE derivative)
  Vec3 xi_dot = Vec3::Zero();       ///< derivative of ControllerState::xi
  Vec3 xi_eta_dot = Vec3::Zero();   ///< derivative of ControllerState::xi_eta
  bool thrust_floor_active = false; ///< the vertical-command floor acted
  bool tilt_limit_active = false;   ///< the tilt limit acted
};

}  // namespace quadtune
