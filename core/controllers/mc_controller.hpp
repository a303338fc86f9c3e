#pragma once
// MC: the controller of Mellinger et al., as the paper restates it (eqs. C.6–C.10), in this
// model's axes (docs/controllers.md). e = r_d - r, xi = int e; e_o = eta_d - eta, xi_eta = int e_o.
//
//   r_c_ddot = r_d_ddot + KdM (r_d_dot - r_dot) + KpM e + KiM xi
//   phi_d    = (x_c_ddot s_psid - y_c_ddot c_psid) / g
//   theta_d  = (x_c_ddot c_psid + y_c_ddot s_psid) / g
//   F        = m^ (g + z_c_ddot),   F >= f_min (guard)
//   tau_bar  = I^ (eta_d_ddot + KpoM e_o + KioM xi_eta + KdoM e_o_dot)
// The attitude law is scaled by I^ [assumption, docs/controllers.md: read without it, the published
// gains put a pole near -38000 rad/s].
#include "core/controller.hpp"
#include "core/controllers/controller_base.hpp"
#include "core/controllers/gain_vector.hpp"
#include "core/controllers/outer_loop.hpp"
#include "core/kinematics.hpp"
#include "core/reductions.hpp"
#include "core/types.hpp"
#include "trajgen/reference.hpp"

namespace quadtune {

/// Diagonal gains of MC; the defaults are the paper's tuned values. Vector order (names()):
/// kp_x kp_y kp_z ki_x ki_y ki_z kd_x kd_y kd_z kpo_phi kpo_theta kpo_psi kio_phi kio_theta
/// kio_psi kdo_phi kdo_theta kdo_psi.
template <class T>
struct McGainsOf : GainsBase<McGainsOf<T>, 18> {
  Vec3Of<T> kp = Vec3Of<T>(19.7999, 9.4806, 28.5796);      ///< KpM [1/s^2]
  Vec3Of<T> ki = Vec3Of<T>(0.1024, 0.095, 0.0921);         ///< KiM [1/s^3]
  Vec3Of<T> kd = Vec3Of<T>(10.7832, 10.1723, 32.632);      ///< KdM [1/s]
  Vec3Of<T> kpo = Vec3Of<T>(2018.5, 4733.5, 282.335);      ///< KpoM [1/s^2]
  Vec3Of<T> kio = Vec3Of<T>(0.1038, 0.1013, 5.0128);       ///< KioM [1/s^3]
  Vec3Of<T> kdo = Vec3Of<T>(88.9676, 195.9768, 108.8706);  ///< KdoM [1/s]
};
using McGains = McGainsOf<double>;
/// MC's gain table (mc_controller.cpp).
const GainTable<McGains, Vec3, McGains::size>& gain_table(GainsTag<McGains>);

template <class T>
class McControllerOf : public ControllerBase<McControllerOf<T>, McGainsOf, T, ControllerKind::MC> {
  using Base = ControllerBase<McControllerOf<T>, McGainsOf, T, ControllerKind::MC>;

 public:
  using Base::Base;
  using Base::compute;
  /// The law, with sin/cos of y.eta already taken (core/controller.hpp).
  ControllerOutputOf<T> compute(const MeasurementOf<T>& y, const Reference& ref,
                                const ControllerStateOf<T>& s, const EulerTrigOf<T>& trig_y) const;

 private:
  using Base::g_, Base::ctx_, Base::I_hat_;
};

using McController = McControllerOf<double>;

template <class T>
ControllerOutputOf<T> McControllerOf<T>::compute(const MeasurementOf<T>& y, const Reference& ref,
                                       const ControllerStateOf<T>& s, const EulerTrigOf<T>& /*trig_y*/) const {
  const QuadParams& p = ctx_.nominal;
  const ControllerOptions& o = ctx_.options;
  ControllerOutputOf<T> out;

  const PositionErrors<T> e = position_errors(y, ref);
  const Vec3Of<T> a_c = ref.acc.template cast<T>() + g_.kd.cwiseProduct(e.e_v) + g_.kp.cwiseProduct(e.e_r) +
                   g_.ki.cwiseProduct(s.xi);
  finish_outer_loop(Vec2Of<T>(yaw_frame(a_c.x(), a_c.y(), sin_cos(ref.psi)) / T(p.g)), e.e_r, s, o, out);
  out.command.F = apply_thrust_floor(p.m * (p.g + a_c.z()), thrust_floor_force(ctx_), o, out);

  const DesiredAttitude<T> d = desired_attitude(s, out.att_d_ddot, ref);
  const Vec3Of<T> e_o = d.eta - y.eta;
  // The nominal inertia is diagonal (QuadParams::inertia()): a product per axis.
  out.command.tau_B = I_hat_.diagonal().template cast<T>().cwiseProduct(d.eta_ddot + g_.kpo.cwiseProduct(e_o) +
                                g_.kio.cwiseProduct(s.xi_eta) +
                                g_.kdo.cwiseProduct(d.eta_dot - y.eta_dot));
  out.xi_eta_dot = e_o;
  return out;
}

}  // namespace quadtune
