#pragma once
// Rigid-body quadrotor (SPEC §2), Newton–Euler form:
//   m dv/dt = R_IB(eta) e_z F - m g e_z + f_aero
//   I dzeta/dt = tau - zeta x (I zeta) + tau_gyro + tau_aero,   deta/dt = W(eta)^-1 zeta
// The plant holds only parameters; derivative() is const and reads only its arguments, so a
// perturbed scenario is simply a plant with other parameters.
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

 private:
  QuadParams p_;
  PlantOptions o_;
};

}  // namespace quadtune
