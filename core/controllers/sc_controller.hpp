#pragma once
// SC: sliding-mode control with a PID-like surface, after Sumantri et al. as the paper
// restates it (eqs. C.11–C.15), in this model's axes (docs/controllers.md). Six channels j over
//   e = [r_d - r ; eta_d - eta],   int e = [xi ; xi_eta]:
//
//   s_j   = e_j_dot + lbar_j e_j + abar_j int(e_j)
//   v_j   = dd_j + lbar_j e_j_dot + abar_j e_j + k3_j s_j + q_j sgn(s_j)
//   dd    = [r_d_ddot ; phi/theta command-filter accelerations ; psi_d_ddot]
//   w     = max(v_z + g, f_min / m^)                       (guard: m^ (v_z + g) >= f_min)
//   F     = m^ sqrt(v_x^2 + v_y^2 + w^2)
//   phi_d = atan( (v_x s_psi - v_y c_psi) / w )
//   th_d  = atan( (v_x c_psi + v_y s_psi) / sqrt((v_x s_psi - v_y c_psi)^2 + w^2) )
//   tau_bar = I^ W(eta) [v_phi, v_th, v_psi] + I^ dW/dt eta_dot + zeta x (I^ zeta)
// (the inverse of Newton–Euler for eta_ddot = v_eta). psi is the measured yaw, as docs/controllers.md
// writes it (PC, WC and MC use psi_d).
// sgn is the true sign (sgn(0) = 0) by default; options.sign_boundary = w > 0 replaces it by
// the boundary layer sat(s / w).
#include <Eigen/Core>

#include "core/controller.hpp"
#include "core/controllers/controller_base.hpp"
#include "core/controllers/gain_vector.hpp"
#include "core/controllers/outer_loop.hpp"
#include "core/kinematics.hpp"
#include "core/reductions.hpp"
#include "core/types.hpp"
#include "trajgen/reference.hpp"

namespace quadtune {

using Vec6 = Eigen::Matrix<double, 6, 1>;
template <class T>
using Vec6Of = Eigen::Matrix<T, 6, 1>;

/// Gains of SC per channel (x, y, z, phi, theta, psi); the defaults are the paper's values.
/// Vector order (names()): k3_x k3_y k3_z k3_phi k3_theta k3_psi, then q_*, lbar_*, abar_* with
/// the same suffixes.
template <class T>
struct ScGainsOf : GainsBase<ScGainsOf<T>, 24> {
  Vec6Of<T> k3 = (Vec6Of<T>() << 3.3354, 1.7149, 1.4739, 23.7404, 48.6369, 47.6822).finished();  ///< [1/s]
  Vec6Of<T> q = (Vec6Of<T>() << 0.2891, 0.3232, 0.4972, 52.6812, 51.2313, 10.5882).finished();   ///< [m/s^2 | rad/s^2]
  Vec6Of<T> lbar = (Vec6Of<T>() << 2.795, 3.8763, 8.5806, 87.8798, 78.4185, 28.87).finished();   ///< [1/s]
  Vec6Of<T> abar = (Vec6Of<T>() << 0.0009, 0.0011, 0.0011, 0.0368, 0.02, 0.0583).finished();     ///< [1/s^2]
};
using ScGains = ScGainsOf<double>;
/// SC's gain table (sc_controller.cpp).
const GainTable<ScGains, Vec6, ScGains::size>& gain_table(GainsTag<ScGains>);

template <class T>
class ScControllerOf : public ControllerBase<ScControllerOf<T>, ScGainsOf, T, ControllerKind::SC> {
  using Base = ControllerBase<ScControllerOf<T>, ScGainsOf, T, ControllerKind::SC>;

 public:
  using Base::Base;
  using Base::compute;
  /// The law, with sin/cos of y.eta already taken (core/controller.hpp).
  ControllerOutputOf<T> compute(const MeasurementOf<T>& y, const Reference& ref,
                                const ControllerStateOf<T>& s, const EulerTrigOf<T>& trig_y) const;

 private:
  using Base::g_, Base::ctx_, Base::I_hat_;

  // sgn or the boundary layer sat(s / w) (docs/controllers.md).
  T sgn(T s) const {
    const double w = ctx_.options.sign_boundary;
    if (w > 0.0) return clamp_of(T(s / w), T(-1.0), T(1.0));
    return select(s > T(0.0), T(1.0), select(s < T(0.0), T(-1.0), T(0.0)));
  }
};

using ScController = ScControllerOf<double>;

template <class T>
ControllerOutputOf<T> ScControllerOf<T>::compute(const MeasurementOf<T>& y, const Reference& ref,
                                       const ControllerStateOf<T>& s, const EulerTrigOf<T>& trig_y) const {
  const QuadParams& p = ctx_.nominal;
  const ControllerOptions& o = ctx_.options;
  ControllerOutputOf<T> out;

  // Position channels j = 0..2: they set the attitude command, so they come first.
  const PositionErrors<T> e = position_errors(y, ref);
  Vec3Of<T> v_r;
  for (int j = 0; j < 3; ++j) {
    const T sj = e.e_v[j] + g_.lbar[j] * e.e_r[j] + g_.abar[j] * s.xi[j];
    v_r[j] = ref.acc[j] + g_.lbar[j] * e.e_v[j] + g_.abar[j] * e.e_r[j] + g_.k3[j] * sj +
             g_.q[j] * sgn(sj);
  }
  const T w = apply_thrust_floor(v_r.z() + p.g, thrust_floor_acceleration(ctx_), o, out);
  out.command.F = p.m * sqrt_of(v_r.x() * v_r.x() + v_r.y() * v_r.y() + w * w);
  // SC uses the measured yaw where the others use psi_d (docs/controllers.md).
  const SinCosOf<T> yaw{trig_y.ss, trig_y.cs};
  finish_outer_loop(attitude_from_force(Vec3Of<T>(v_r.x(), v_r.y(), w), yaw), e.e_r, s, o, out);

  // Attitude channels j = 3..5.
  const DesiredAttitude<T> d = desired_attitude(s, out.att_d_ddot, ref);
  const Vec3Of<T> e_o = d.eta - y.eta;
  const Vec3Of<T> e_o_dot = d.eta_dot - y.eta_dot;
  Vec3Of<T> v_o;
  for (int j = 0; j < 3; ++j) {
    const int c = 3 + j;
    const T sj = e_o_dot[j] + g_.lbar[c] * e_o[j] + g_.abar[c] * s.xi_eta[j];
    v_o[j] = d.eta_ddot[j] + g_.lbar[c] * e_o_dot[j] + g_.abar[c] * e_o[j] + g_.k3[c] * sj +
             g_.q[c] * sgn(sj);
  }
  const Mat3Of<T> I_hat = I_hat_.template cast<T>();
  const Vec3Of<T> Iz = I_hat * y.zeta_B;
  out.command.tau_B =
      I_hat * (trig_y.W() * v_o + trig_y.W_dot(y.eta_dot) * y.eta_dot) + cross3(y.zeta_B, Iz);
  out.xi_eta_dot = e_o;
  return out;
}

}  // namespace quadtune
