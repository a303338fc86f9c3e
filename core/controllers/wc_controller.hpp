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
#include "core/controller.hpp"
#include "core/controllers/controller_base.hpp"
#include "core/controllers/gain_vector.hpp"
#include "core/controllers/outer_loop.hpp"
#include "core/kinematics.hpp"
#include "core/reductions.hpp"
#include "core/types.hpp"
#include "trajgen/reference.hpp"

namespace quadtune {

/// Gains of WC; the defaults are the paper's tuned values. Vector order (names()): kpx kix kdx
/// kpy kiy kdy kpz kiz kdz kp_phi kd_phi kp_theta kd_theta kp_psi kd_psi.
template <class T>
struct WcGainsOf : GainsBase<WcGainsOf<T>, 15> {
  Vec3Of<T> kp = Vec3Of<T>(0.8493, 0.8358, 5.4532);         ///< kpx kpy [rad/m], kpz [N/m]
  Vec3Of<T> ki = Vec3Of<T>(0.0104, 0.0082, 0.079);          ///< kix kiy [rad/(m s)], kiz [N/(m s)]
  Vec3Of<T> kd = Vec3Of<T>(0.8577, 1.1615, 3.1281);         ///< kdx kdy [rad s/m], kdz [N s/m]
  Vec3Of<T> kp_att = Vec3Of<T>(37.862, 37.5587, 88.3806);   ///< kp_phi kp_theta kp_psi [N m/rad]
  Vec3Of<T> kd_att = Vec3Of<T>(4.4508, 5.1839, 6.5328);     ///< kd_phi kd_theta kd_psi [N m s/rad]
};
using WcGains = WcGainsOf<double>;
/// WC's gain table (wc_controller.cpp).
const GainTable<WcGains, Vec3, WcGains::size>& gain_table(GainsTag<WcGains>);

template <class T>
class WcControllerOf : public ControllerBase<WcControllerOf<T>, WcGainsOf, T, ControllerKind::WC> {
  using Base = ControllerBase<WcControllerOf<T>, WcGainsOf, T, ControllerKind::WC>;

 public:
  using Base::Base;
  using Base::compute;
  /// The law, with sin/cos of y.eta already taken (core/controller.hpp).
  ControllerOutputOf<T> compute(const MeasurementOf<T>& y, const Reference& ref,
                                const ControllerStateOf<T>& s, const EulerTrigOf<T>& trig_y) const;

 private:
  using Base::g_, Base::ctx_;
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
