#pragma once
// PC: the proposed robust PID controller of Miranda-Colorado & Aguilar (2019), eqs. 35–40
// (SPEC §4). Errors are desired minus actual: r~ = r_d - r, eta~ = eta_d - eta.
//
// Outer loop (position PID with gravity and acceleration feed-forward):
//   f_p   = m^ g e_z + m^ r_d_ddot + Kp r~ + Kd r~_dot + Ki xi,        dxi/dt = r~
//   f_pz  <- max(f_pz, f_min),  f_min = thrust_floor_factor m^ g        (guard)
//   F     = f_pz / (c_phi c_th)                                          (measured angles)
//   phi_d = atan( (s_psid f_px - c_psid f_py) / f_pz )
//   th_d  = atan( (c_psid f_px + s_psid f_py) / sqrt((s_psid f_px - c_psid f_py)^2 + f_pz^2) )
// (the attitude for which R(eta_d) e_z is parallel to f_p at yaw psi_d), then the tilt
// limit and the command filter (core/command_filter.hpp).
//
// Inner loop (model-based, on the Euler–Lagrange form M_o eta_ddot + C_o eta_dot = tau_o):
//   s       = eta~_dot + Lambda eta~
//   tau_o   = M^_o(eta) (eta_d_ddot + Lambda eta~_dot) + C^_o(eta, eta_dot) (eta_d_dot + Lambda eta~) + K s
//   tau_bar = W(eta)^-T tau_o
// with M^_o, C^_o at the measured eta and eta_dot (C_o from the Christoffel symbols).
#include <array>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "core/controller.hpp"
#include "core/controllers/controller_kind.hpp"
#include "core/kinematics.hpp"
#include "core/types.hpp"
#include "trajgen/reference.hpp"

namespace quadtune {

/// Diagonal gains of PC; the defaults are the paper's tuned values.
struct PcGains {
  Vec3 kp = Vec3(9.3026, 5.4638, 13.6632);      ///< position P [N/m]
  Vec3 kd = Vec3(6.3434, 6.3917, 6.4503);       ///< position D [N s/m]
  Vec3 ki = Vec3(0.0926, 0.0197, 0.0959);       ///< position I [N/(m s)]
  Vec3 lambda = Vec3(21.2403, 19.8394, 10.8302);///< sliding-surface slope [1/s]
  Vec3 k = Vec3(0.4723, 0.4801, 2.3441);        ///< surface gain [N m s/rad]

  static constexpr std::size_t size = 15;
  /// kp_x kp_y kp_z kd_x kd_y kd_z ki_x ki_y ki_z lambda_phi lambda_theta lambda_psi
  /// k_phi k_theta k_psi — the order of to_vector().
  static const std::array<std::string_view, size>& names();
  /// What each gain is, with its unit; same order.
  static const std::array<std::string_view, size>& docs();
  static PcGains paper() { return PcGains{}; }

  Eigen::VectorXd to_vector() const;
  /// Throws std::invalid_argument when v.size() != 15.
  static PcGains from_vector(const Eigen::VectorXd& v);

  /// "pc.kp_x = -1: must be a finite number >= 0", or nullopt.
  [[nodiscard]] std::optional<std::string> validate() const;
};

class PcController {
 public:
  using Gains = PcGains;
  static constexpr ControllerKind kind = ControllerKind::PC;

  /// Throws std::invalid_argument when the gains, the options or the nominal model are invalid.
  PcController(const PcGains& gains, const ControllerContext& context);

  /// Allocation-free; one sin/cos per angle.
  ControllerOutput compute(const Measurement& y, const Reference& ref,
                           const ControllerState& s) const {
    return compute(y, ref, s, EulerTrig(y.eta));
  }
  /// The same with sin/cos of y.eta already taken (core/controller.hpp).
  ControllerOutput compute(const Measurement& y, const Reference& ref,
                           const ControllerState& s, const EulerTrig& trig_y) const;

  const PcGains& gains() const { return g_; }
  const ControllerContext& context() const { return ctx_; }

 private:
  PcGains g_;
  ControllerContext ctx_;
  Mat3 I_hat_;
};

}  // namespace quadtune
