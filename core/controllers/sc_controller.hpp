#pragma once
// SC: sliding-mode control with a PID-like surface, after Sumantri et al. as the paper
// restates it (eqs. C.11–C.15), in this model's axes (SPEC §4). Six channels j over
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
// (the inverse of Newton–Euler for eta_ddot = v_eta). psi is the measured yaw, as SPEC
// writes it (PC, WC and MC use psi_d).
// sgn is the true sign (sgn(0) = 0) by default; options.sign_boundary = w > 0 replaces it by
// the boundary layer sat(s / w).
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

using Vec6 = Eigen::Matrix<double, 6, 1>;

/// Gains of SC per channel (x, y, z, phi, theta, psi); the defaults are the paper's values.
struct ScGains {
  Vec6 k3 = (Vec6() << 3.3354, 1.7149, 1.4739, 23.7404, 48.6369, 47.6822).finished();  ///< [1/s]
  Vec6 q = (Vec6() << 0.2891, 0.3232, 0.4972, 52.6812, 51.2313, 10.5882).finished();   ///< [m/s^2 | rad/s^2]
  Vec6 lbar = (Vec6() << 2.795, 3.8763, 8.5806, 87.8798, 78.4185, 28.87).finished();   ///< [1/s]
  Vec6 abar = (Vec6() << 0.0009, 0.0011, 0.0011, 0.0368, 0.02, 0.0583).finished();     ///< [1/s^2]

  static constexpr std::size_t size = 24;
  /// k3_x k3_y k3_z k3_phi k3_theta k3_psi, then q_*, lbar_*, abar_* with the same suffixes —
  /// the order of to_vector().
  static const std::array<std::string_view, size>& names();
  /// What each gain is, with its unit; same order.
  static const std::array<std::string_view, size>& docs();
  static ScGains paper() { return ScGains{}; }

  Eigen::VectorXd to_vector() const;
  /// Throws std::invalid_argument when v.size() != 24.
  static ScGains from_vector(const Eigen::VectorXd& v);

  [[nodiscard]] std::optional<std::string> validate() const;
};

class ScController {
 public:
  using Gains = ScGains;
  static constexpr ControllerKind kind = ControllerKind::SC;

  /// Throws std::invalid_argument when the gains, the options or the nominal model are invalid.
  ScController(const ScGains& gains, const ControllerContext& context);

  ControllerOutput compute(const Measurement& y, const Reference& ref,
                           const ControllerState& s) const {
    return compute(y, ref, s, EulerTrig(y.eta));
  }
  /// The same with sin/cos of y.eta already taken (core/controller.hpp).
  ControllerOutput compute(const Measurement& y, const Reference& ref,
                           const ControllerState& s, const EulerTrig& trig_y) const;

  const ScGains& gains() const { return g_; }
  const ControllerContext& context() const { return ctx_; }

 private:
  double sgn(double s) const;

  ScGains g_;
  ControllerContext ctx_;
  Mat3 I_hat_;
};

}  // namespace quadtune
