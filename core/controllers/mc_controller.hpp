#pragma once
// MC: the controller of Mellinger et al., as the paper restates it (eqs. C.6–C.10), in this
// model's axes (SPEC §4). e = r_d - r, xi = int e; e_o = eta_d - eta, xi_eta = int e_o.
//
//   r_c_ddot = r_d_ddot + KdM (r_d_dot - r_dot) + KpM e + KiM xi
//   phi_d    = (x_c_ddot s_psid - y_c_ddot c_psid) / g
//   theta_d  = (x_c_ddot c_psid + y_c_ddot s_psid) / g
//   F        = m^ (g + z_c_ddot),   F >= f_min (guard)
//   tau_bar  = I^ (eta_d_ddot + KpoM e_o + KioM xi_eta + KdoM e_o_dot)
// The attitude law is scaled by I^ [assumption, SPEC §4: read without it, the published
// gains put a pole near -38000 rad/s].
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

/// Diagonal gains of MC; the defaults are the paper's tuned values.
struct McGains {
  Vec3 kp = Vec3(19.7999, 9.4806, 28.5796);      ///< KpM [1/s^2]
  Vec3 ki = Vec3(0.1024, 0.095, 0.0921);         ///< KiM [1/s^3]
  Vec3 kd = Vec3(10.7832, 10.1723, 32.632);      ///< KdM [1/s]
  Vec3 kpo = Vec3(2018.5, 4733.5, 282.335);      ///< KpoM [1/s^2]
  Vec3 kio = Vec3(0.1038, 0.1013, 5.0128);       ///< KioM [1/s^3]
  Vec3 kdo = Vec3(88.9676, 195.9768, 108.8706);  ///< KdoM [1/s]

  static constexpr std::size_t size = 18;
  /// kp_x kp_y kp_z ki_x ki_y ki_z kd_x kd_y kd_z kpo_phi kpo_theta kpo_psi
  /// kio_phi kio_theta kio_psi kdo_phi kdo_theta kdo_psi — the order of to_vector().
  static const std::array<std::string_view, size>& names();
  /// What each gain is, with its unit; same order.
  static const std::array<std::string_view, size>& docs();
  static McGains paper() { return McGains{}; }

  Eigen::VectorXd to_vector() const;
  /// Throws std::invalid_argument when v.size() != 18.
  static McGains from_vector(const Eigen::VectorXd& v);

  [[nodiscard]] std::optional<std::string> validate() const;
};

class McController {
 public:
  using Gains = McGains;
  static constexpr ControllerKind kind = ControllerKind::MC;

  /// Throws std::invalid_argument when the gains, the options or the nominal model are invalid.
  McController(const McGains& gains, const ControllerContext& context);

  ControllerOutput compute(const Measurement& y, const Reference& ref,
                           const ControllerState& s) const {
    return compute(y, ref, s, EulerTrig(y.eta));
  }
  /// The same with sin/cos of y.eta already taken (core/controller.hpp).
  ControllerOutput compute(const Measurement& y, const Reference& ref,
                           const ControllerState& s, const EulerTrig& trig_y) const;

  const McGains& gains() const { return g_; }
  const ControllerContext& context() const { return ctx_; }

 private:
  McGains g_;
  ControllerContext ctx_;
  Mat3 I_hat_;
};

}  // namespace quadtune
