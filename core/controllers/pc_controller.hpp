#pragma once
// PC: the proposed robust PID controller of Miranda-Colorado & Aguilar (2019), eqs. 35–40
// (docs/controllers.md). Errors are desired minus actual: r~ = r_d - r, eta~ = eta_d - eta.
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
#include "core/controller.hpp"
#include "core/controllers/controller_base.hpp"
#include "core/controllers/gain_vector.hpp"
#include "core/controllers/outer_loop.hpp"
#include "core/kinematics.hpp"
#include "core/reductions.hpp"
#include "core/types.hpp"
#include "trajgen/reference.hpp"

namespace quadtune {

/// Diagonal gains of PC; the defaults are the paper's tuned values. T is double, or Lanes<W>
/// for W candidates' gains side by side (core/lanes.hpp). Vector order (names()): kp_x kp_y
/// kp_z kd_x kd_y kd_z ki_x ki_y ki_z lambda_phi lambda_theta lambda_psi k_phi k_theta k_psi.
template <class T>
struct PcGainsOf : GainsBase<PcGainsOf<T>, 15> {
  Vec3Of<T> kp = Vec3Of<T>(9.3026, 5.4638, 13.6632);      ///< position P [N/m]
  Vec3Of<T> kd = Vec3Of<T>(6.3434, 6.3917, 6.4503);       ///< position D [N s/m]
  Vec3Of<T> ki = Vec3Of<T>(0.0926, 0.0197, 0.0959);       ///< position I [N/(m s)]
  Vec3Of<T> lambda = Vec3Of<T>(21.2403, 19.8394, 10.8302);///< sliding-surface slope [1/s]
  Vec3Of<T> k = Vec3Of<T>(0.4723, 0.4801, 2.3441);        ///< surface gain [N m s/rad]
};
using PcGains = PcGainsOf<double>;
/// PC's gain table (pc_controller.cpp).
const GainTable<PcGains, Vec3, PcGains::size>& gain_table(GainsTag<PcGains>);

namespace detail {

/// The inner loop's model terms M^_o a + C^_o b as products on the sparse W (docs/model.md) and
/// a diagonal I, never forming M_o or C_o as dense matrices:
///   M_o a       = W^T I W a
///   dM_i        = A_i + A_i^T,  A_i = W^T I dW_i                 (dM_o/deta_i; zero for psi)
///   (C_o b)_k   = 1/2 [ sum_i e_i (dM_i b)_k + sum_j b_j (dM_j e)_k - e . (dM_k b) ]
/// with e = eta_dot: the Christoffel sum C_kj = sum_i 1/2 (dM_kj/deta_i + dM_ki/deta_j -
/// dM_ij/deta_k) e_i of core/euler_lagrange.hpp applied to b, in another summation order
/// (equal to rounding; tests/core/controllers_test.cpp checks PC's torque against the dense
/// form).
/// dW_phi has only its third column, u = (s_phi s_th, c_phi, -s_phi c_th), so A_phi has only
/// its third column a = W^T I u and
///   dM_phi = [0 0 a0; 0 0 a1; a0 a1 2 a2].
/// dW_theta has columns p = (-s_th, 0, c_th) and q = -c_phi (c_th, 0, s_th) (first and third);
/// the middle rows of W^T I p and W^T I q vanish (W's middle row is e_y), so with
/// P = W^T I p and Q = W^T I q
///   dM_theta = [2 P0 0 r; 0 0 0; r 0 2 Q2],  r = Q0 + P2.
template <class T>
class PcInnerModel {
 public:
  using V = Vec3Of<T>;
  PcInnerModel(const Vec3& I, const EulerTrigOf<T>& tr)
      : I_(I.cast<T>()), sf_(tr.sf), st_(tr.st), ct_(tr.ct), cfst_(tr.cf * tr.st),
        cfct_(tr.cf * tr.ct) {
    const T sfst = tr.sf * tr.st, sfct = tr.sf * tr.ct;
    a_ = Wt(V(I[0] * sfst, I[1] * tr.cf, -I[2] * sfct));
    const V P = Wt(V(-I[0] * tr.st, T(0.0), I[2] * tr.ct));
    const V Q = Wt(V(-I[0] * cfct_, T(0.0), -I[2] * cfst_));
    p0_ = 2.0 * P[0];
    q2_ = 2.0 * Q[2];
    r_ = Q[0] + P[2];
  }

  V M_times(const V& a) const { return Wt(I_.cwiseProduct(W(a))); }

  V C_times(const V& e, const V& b) const {
    const V d0b = dM_phi(b), d1b = dM_theta(b), d0e = dM_phi(e), d1e = dM_theta(e);
    V c = e[0] * d0b + e[1] * d1b + b[0] * d0e + b[1] * d1e;
    c[0] -= dot3(e, d0b);
    c[1] -= e[0] * d1b[0] + e[2] * d1b[2];  // e . dM_theta b; its middle entry is zero
    return 0.5 * c;
  }

 private:
  // W = [ct 0 -cf st; 0 1 sf; st 0 cf ct].
  V W(const V& x) const {
    return V(ct_ * x[0] - cfst_ * x[2], x[1] + sf_ * x[2], st_ * x[0] + cfct_ * x[2]);
  }
  V Wt(const V& y) const {
    return V(ct_ * y[0] + st_ * y[2], y[1], -cfst_ * y[0] + sf_ * y[1] + cfct_ * y[2]);
  }
  V dM_phi(const V& x) const {
    return V(a_[0] * x[2], a_[1] * x[2], a_[0] * x[0] + a_[1] * x[1] + 2.0 * a_[2] * x[2]);
  }
  V dM_theta(const V& x) const {
    return V(p0_ * x[0] + r_ * x[2], T(0.0), r_ * x[0] + q2_ * x[2]);
  }

  // Copies, not references: the compiler may keep them in registers.
  const V I_;
  const T sf_, st_, ct_, cfst_, cfct_;
  V a_;              // third column of A_phi
  T p0_, q2_, r_;    // dM_theta's entries
};

}  // namespace detail

template <class T>
class PcControllerOf : public ControllerBase<PcControllerOf<T>, PcGainsOf, T, ControllerKind::PC> {
  using Base = ControllerBase<PcControllerOf<T>, PcGainsOf, T, ControllerKind::PC>;

 public:
  using Base::Base;
  using Base::compute;
  /// The law, with sin/cos of y.eta already taken (core/controller.hpp).
  ControllerOutputOf<T> compute(const MeasurementOf<T>& y, const Reference& ref,
                                const ControllerStateOf<T>& s, const EulerTrigOf<T>& trig_y) const;

 private:
  using Base::g_, Base::ctx_, Base::I_hat_;
};
using PcController = PcControllerOf<double>;

template <class T>
ControllerOutputOf<T> PcControllerOf<T>::compute(const MeasurementOf<T>& y, const Reference& ref,
                                                 const ControllerStateOf<T>& s,
                                                 const EulerTrigOf<T>& trig_y) const {
  const QuadParams& p = ctx_.nominal;
  const ControllerOptions& o = ctx_.options;
  ControllerOutputOf<T> out;

  // Outer loop.
  const PositionErrors<T> e = position_errors(y, ref);
  Vec3Of<T> f_p = (p.m * ref.acc).template cast<T>() + g_.kp.cwiseProduct(e.e_r) +
                  g_.kd.cwiseProduct(e.e_v) + g_.ki.cwiseProduct(s.xi);
  f_p.z() += p.m * p.g;
  f_p.z() = apply_thrust_floor(T(f_p.z()), thrust_floor_force(ctx_), o, out);
  finish_outer_loop(attitude_from_force(f_p, sin_cos(ref.psi)), e.e_r, s, o, out);
  const EulerTrigOf<T>& tr = trig_y;
  out.command.F = f_p.z() / (tr.cf * tr.ct);

  // Inner loop.
  const DesiredAttitude<T> d = desired_attitude(s, out.att_d_ddot, ref);
  const Vec3Of<T> e_eta = d.eta - y.eta;
  const Vec3Of<T> e_eta_dot = d.eta_dot - y.eta_dot;
  const Vec3Of<T> surface = e_eta_dot + g_.lambda.cwiseProduct(e_eta);
  const detail::PcInnerModel<T> model(I_hat_.diagonal(), tr);
  const Vec3Of<T> tau_o = model.M_times(d.eta_ddot + g_.lambda.cwiseProduct(e_eta_dot)) +
                          model.C_times(y.eta_dot, d.eta_dot + g_.lambda.cwiseProduct(e_eta)) +
                          g_.k.cwiseProduct(surface);
  // tau_bar = W^-T tau_o, the columns of W^-1 (core/kinematics.hpp) written out.
  const T inv_cf = 1.0 / tr.cf;
  out.command.tau_B = Vec3Of<T>(
      tr.ct * tau_o[0] + (tr.sf * tr.st * tau_o[1] - tr.st * tau_o[2]) * inv_cf, tau_o[1],
      tr.st * tau_o[0] + (tr.ct * tau_o[2] - tr.sf * tr.ct * tau_o[1]) * inv_cf);

  // PC has no attitude integrator; its state stays at zero.
  out.xi_eta_dot.setZero();
  return out;
}

}  // namespace quadtune
