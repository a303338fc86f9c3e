#pragma once
// Rigid-body quadrotor (SPEC §2), Newton–Euler form:
//   m dv/dt = R_IB(eta) e_z F - m g e_z + f_aero
//   I dzeta/dt = tau - zeta x (I zeta) + tau_gyro + tau_aero,   deta/dt = W(eta)^-1 zeta
// The plant holds only parameters; derivative() is const and reads only its arguments, so a
// perturbed scenario is simply a plant with other parameters.
#include <Eigen/Geometry>

#include "core/disturbance.hpp"
#include "core/kinematics.hpp"
#include "core/params.hpp"
#include "core/types.hpp"

namespace quadtune {

struct PlantOptions {
  bool aero_drag = false;       ///< f_aero, tau_aero on (perturbed cases)
  bool gyroscopic = false;      ///< rotor gyroscopic torque on (perturbed cases)
  Vec3 wind_I = Vec3::Zero();   ///< constant wind velocity [m/s]
};

struct RigidStateDerivative {
  Vec3 r_dot = Vec3::Zero();
  Vec3 v_dot = Vec3::Zero();
  Vec3 eta_dot = Vec3::Zero();
  Vec3 zeta_dot = Vec3::Zero();
};

class Plant {
 public:
  Plant(const QuadParams& params, const PlantOptions& options) : p_(params), o_(options) {}

  /// State derivative under the applied wrench `u`, rotor speeds `w` [rad/s] (for the
  /// gyroscopic torque).
  RigidStateDerivative derivative(const RigidState& x, const Wrench& u, const Vec4& w) const;

  /// The same with the sin/cos of x.eta already taken (the simulation shares them).
  RigidStateDerivative derivative(const RigidState& x, const Wrench& u, const Vec4& w,
                                  const EulerTrig& trig) const;

  const QuadParams& params() const { return p_; }
  const PlantOptions& options() const { return o_; }
  /// The wind the drag model sees from now on (turbulence changes it once per grid step).
  void set_wind(const Vec3& wind_I) { o_.wind_I = wind_I; }

 private:
  QuadParams p_;
  PlantOptions o_;
};

// Inline: the simulation calls it at every solver stage with trigonometry it already has.
inline RigidStateDerivative Plant::derivative(const RigidState& x, const Wrench& u,
                                              const Vec4& w, const EulerTrig& trig) const {
  // One sin/cos per angle for both the thrust axis (third column of R_IB) and W^-1.
  const double sf = trig.sf, cf = trig.cf;
  const double st = trig.st, ct = trig.ct;

  RigidStateDerivative dx;
  dx.r_dot = x.v_I;

  Vec3 force_I = u.F * thrust_axis_I(trig);
  force_I[2] -= p_.m * p_.g;
  if (o_.aero_drag) force_I += aero_force_I(p_, x.v_I, o_.wind_I);
  dx.v_dot = force_I / p_.m;

  // eta_dot = W^-1 zeta, rows of W^-1 written out: psi_dot = (c_th r - s_th p) / c_phi and
  // theta_dot = q - s_phi psi_dot follow from zeta = W eta_dot.
  const Vec3& z = x.zeta_B;
  const double psi_dot = (ct * z[2] - st * z[0]) / cf;
  dx.eta_dot = Vec3(ct * z[0] + st * z[2], z[1] - sf * psi_dot, psi_dot);

  const Vec3 I_diag(p_.Ixx, p_.Iyy, p_.Izz);
  Vec3 torque_B = u.tau_B - z.cross(I_diag.cwiseProduct(z));
  if (o_.gyroscopic) torque_B += gyro_torque_B(p_, z, w);
  if (o_.aero_drag) torque_B += aero_torque_B(p_, z);
  dx.zeta_dot = torque_B.cwiseQuotient(I_diag);
  return dx;
}

}  // namespace quadtune
