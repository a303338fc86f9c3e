#pragma once
// WC: the PID/PD controller of Wang et al., as the paper restates it (eqs. C.2–C.5), in this
// model's axes (docs/controllers.md). e = r_d - r, xi = int e.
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
#include <type_traits>

#include <Eigen/Core>

#include "core/controller.hpp"
#include "core/controllers/gain_vector.hpp"
#include "core/controllers/outer_loop.hpp"
#include "core/reductions.hpp"
#include "core/controllers/controller_kind.hpp"
#include "core/kinematics.hpp"
#include "core/types.hpp"
#include "trajgen/reference.hpp"

namespace quadtune {

/// Gains of WC; the defaults are the paper's tuned values.
template <class T>
struct WcGainsOf {
  Vec3Of<T> kp = Vec3Of<T>(0.8493, 0.8358, 5.4532);         ///< kpx kpy [rad/m], kpz [N/m]
  Vec3Of<T> ki = Vec3Of<T>(0.0104, 0.0082, 0.079);          ///< kix kiy [rad/(m s)], kiz [N/(m s)]
  Vec3Of<T> kd = Vec3Of<T>(0.8577, 1.1615, 3.1281);         ///< kdx kdy [rad s/m], kdz [N s/m]
  Vec3Of<T> kp_att = Vec3Of<T>(37.862, 37.5587, 88.3806);   ///< kp_phi kp_theta kp_psi [N m/rad]
  Vec3Of<T> kd_att = Vec3Of<T>(4.4508, 5.1839, 6.5328);     ///< kd_phi kd_theta kd_psi [N m s/rad]

  static constexpr std::size_t size = 15;
  /// kpx kix kdx kpy kiy kdy kpz kiz kdz kp_phi kd_phi kp_theta kd_theta kp_psi kd_psi —
  /// the order of to_vector().
  static const std::array<std::string_view, size>& names();
  /// What each gain is, with its unit; same order.
  static const std::array<std::string_view, size>& docs();
  static WcGainsOf paper() { return WcGainsOf{}; }

  Eigen::VectorXd to_vector() const;
  /// Throws std::invalid_argument when v.size() != 15.
  static WcGainsOf from_vector(const Eigen::VectorXd& v);

  [[nodiscard]] std::optional<std::string> validate() const;
};
using WcGains = WcGainsOf<double>;
template <> const std::array<std::string_view, WcGains::size>& WcGains::names();
template <> const std::array<std::string_view, WcGains::size>& WcGains::docs();
template <> Eigen::VectorXd WcGains::to_vector() const;
template <> WcGains WcGains::from_vector(const Eigen::VectorXd& v);
template <> std::optional<std::string> WcGains::validate() const;

template <class T>
class WcControllerOf {
 public:
  using Gains = WcGainsOf<T>;
  using Number = T;
  static constexpr ControllerKind kind = ControllerKind::WC;

  /// Throws std::invalid_argument when the gains, the options or the nominal model are invalid.
  WcControllerOf(const Gains& gains, const ControllerContext& context)
      : g_(gains), ctx_(context) {
    if constexpr (std::is_same_v<T, double>) check_controller_inputs(g_.validate(), ctx_);
  }

  ControllerOutputOf<T> compute(const MeasurementOf<T>& y, const Reference& ref,
                                const ControllerStateOf<T>& s) const {
    return compute(y, ref, s, EulerTrigOf<T>(y.eta));
  }
  /// The same with sin/cos of y.eta already taken (core/controller.hpp).
  ControllerOutputOf<T> compute(const MeasurementOf<T>& y, const Reference& ref,
                                const ControllerStateOf<T>& s, const EulerTrigOf<T>& trig_y) const;

  const Gains& gains() const { return g_; }
  const ControllerContext& context() const { return ctx_; }

 private:
  Gains g_;
  ControllerContext ctx_;
};

using WcController = WcControllerOf<double>;

template <class T>
ControllerOutputOf<T> WcControllerOf<T>::compute(const MeasurementOf<T>& y, const Reference& ref,
                                       const ControllerStateOf<T>& s, const EulerTrigOf<T>& trig_y) const {
  const QuadParams& p = ctx_.nominal;
  const ControllerOptions& o = ctx_.options;
  ControllerOutputOf<T> out;

  const PositionErrors<T> e = position_errors(y, ref);
  const Vec3Of<T> u = g_.kp.cwiseProduct(e.e_r) + g_.ki.cwiseProduct(s.xi) + g_.kd.cwiseProduct(e.e_v);
  finish_outer_loop(yaw_frame(u.x(), u.y(), sin_cos(ref.psi)), e.e_r, s, o, out);

  const T cf = trig_y.cf, ct = trig_y.ct;
  out.command.F =
      apply_thrust_floor(p.m * p.g / (cf * ct) + u.z(), thrust_floor_force(ctx_), o, out);

  const DesiredAttitude<T> d = desired_attitude(s, out.att_d_ddot, ref);
  out.command.tau_B = g_.kp_att.cwiseProduct(d.eta - y.eta) - g_.kd_att.cwiseProduct(y.eta_dot);
  // WC has no attitude integrator; its state stays at zero.
  out.xi_eta_dot.setZero();
  return out;
}

}  // namespace quadtune
