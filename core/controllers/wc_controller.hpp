#pragma once
// WC: the PID/PD controller of Wang et al., as the paper restates it (eqs. C.2–C.5), in this
// model's axes (SPEC §4). e = r_d - r, xi = int e.
//
//   u_x     = kpx e_x + kix xi_x + kdx e_x_dot
//   u_y     = kpy e_y + kiy xi_y + kdy e_y_dot
//   theta_d = u_x c_psid + u_y s_psid        (positive pitch accelerates +x)
//   phi_d   = u_x s_psid - u_y c_psid        (positive roll accelerates -y)
//   F       = m^ g / (c_phi c_th) + kpz e_z + kiz xi_z + kdz e_z_dot,   F >= f_min (guard)
//   tau_bar = KpW (eta_d - eta) - KdW eta_dot          (eta_d from the command filter)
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

/// Gains of WC; the defaults are the paper's tuned values.
struct WcGains {
  Vec3 kp = Vec3(0.8493, 0.8358, 5.4532);         ///< kpx kpy [rad/m], kpz [N/m]
  Vec3 ki = Vec3(0.0104, 0.0082, 0.079);          ///< kix kiy [rad/(m s)], kiz [N/(m s)]
  Vec3 kd = Vec3(0.8577, 1.1615, 3.1281);         ///< kdx kdy [rad s/m], kdz [N s/m]
  Vec3 kp_att = Vec3(37.862, 37.5587, 88.3806);   ///< kp_phi kp_theta kp_psi [N m/rad]
  Vec3 kd_att = Vec3(4.4508, 5.1839, 6.5328);     ///< kd_phi kd_theta kd_psi [N m s/rad]

  static constexpr std::size_t size = 15;
  /// kpx kix kdx kpy kiy kdy kpz kiz kdz kp_phi kd_phi kp_theta kd_theta kp_psi kd_psi —
  /// the order of to_vector().
  static const std::array<std::string_view, size>& names();
  /// What each gain is, with its unit; same order.
  static const std::array<std::string_view, size>& docs();
  static WcGains paper() { return WcGains{}; }

  Eigen::VectorXd to_vector() const;
  /// Throws std::invalid_argument when v.size() != 15.
  static WcGains from_vector(const Eigen::VectorXd& v);

  [[nodiscard]] std::optional<std::string> validate() const;
};

class WcController {
 public:
  using Gains = WcGains;
  static constexpr ControllerKind kind = ControllerKind::WC;

  /// Throws std::invalid_argument when the gains, the options or the nominal model are invalid.
  WcController(const WcGains& gains, const ControllerContext& context);

  ControllerOutput compute(const Measurement& y, const Reference& ref,
                           const ControllerState& s) const {
    return compute(y, ref, s, EulerTrig(y.eta));
  }
  /// The same with sin/cos of y.eta already taken (core/controller.hpp).
  ControllerOutput compute(const Measurement& y, const Reference& ref,
                           const ControllerState& s, const EulerTrig& trig_y) const;

  const WcGains& gains() const { return g_; }
  const ControllerContext& context() const { return ctx_; }

 private:
  WcGains g_;
  ControllerContext ctx_;
};

}  // namespace quadtune
