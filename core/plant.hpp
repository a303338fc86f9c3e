#pragma once
// Rigid-body quadrotor (docs/model.md#2-plant), Newton–Euler form:
//   m dv/dt = R_IB(eta) e_z F - m g e_z + f_aero
//   I dzeta/dt = tau - zeta x (I zeta) + tau_gyro + tau_aero,   deta/dt = W(eta)^-1 zeta
// The plant holds only parameters; derivative() is const and reads only its arguments, so a
// perturbed scenario is simply a plant with other parameters.
#include <Eigen/Geometry>

#include "core/disturbance.hpp"
#include "core/kinematics.hpp"
#include "core/params.hpp"
#include "core/reductions.hpp"
#include "core/types.hpp"

namespace quadtune {

/// T is double for one simulation, Lanes<W> for W in lockstep (core/lanes.hpp).
template <class T>
struct PlantOptionsOf {
  bool aero_drag = false;                 ///< f_aero, tau_aero on (perturbed cases)
  bool gyroscopic = false;                ///< rotor gyroscopic torque on (perturbed cases)
  Vec3Of<T> wind_I = Vec3Of<T>::Zero();   ///< constant wind velocity [m/s]
};
using PlantOptions = PlantOptionsOf<double>;

template <class T>
struct RigidStateDerivativeOf {
  Vec3Of<T> r_dot = Vec3Of<T>::Zero();
  Vec3Of<T> v_dot = Vec3Of<T>::Zero();
  Vec3Of<T> eta_dot = Vec3Of<T>::Zero();
  Vec3Of<T> zeta_dot = Vec3Of<T>::Zero();
};
using RigidStateDerivative = RigidStateDerivativeOf<double>;

template <class T>
class PlantOf {
 public:
  PlantOf(const QuadParamsOf<T>& params, const PlantOptionsOf<T>& options)
      : p_(params), o_(options) {}

  /// State derivative under the applied wrench `u`, rotor speeds `w` [rad/s] (for the
  /// gyroscopic torque).
  RigidStateDerivativeOf<T> derivative(const RigidStateOf<T>& x, const WrenchOf<T>& u,
                                       const Vec4Of<T>& w) const {
    return derivative(x, u, w, EulerTrigOf<T>(x.eta));
  }

  /// The same with the sin/cos of x.eta already taken (the simulation shares them).
  RigidStateDerivativeOf<T> derivative(const RigidStateOf<T>& x, const WrenchOf<T>& u,
                                       const Vec4Of<T>& w, const EulerTrigOf<T>& trig) const;

  const QuadParamsOf<T>& params() const { return p_; }
  const PlantOptionsOf<T>& options() const { return o_; }
  /// The wind the drag model sees from now on (turbulence changes it once per grid step).
  void set_wind(const Vec3Of<T>& wind_I) { o_.wind_I = wind_I; }

 private:
  QuadParamsOf<T> p_;
  PlantOptionsOf<T> o_;
};
using Plant = PlantOf<double>;

// Inline: the simulation calls it at every solver stage with trigonometry it already has.
template <class T>
inline RigidStateDerivativeOf<T> PlantOf<T>::derivative(const RigidStateOf<T>& x,
                                                        const WrenchOf<T>& u, const Vec4Of<T>& w,
                                                        const EulerTrigOf<T>& trig) const {
  // One sin/cos per angle for both the thrust axis (third column of R_IB) and W^-1.
  const T sf = trig.sf, cf = trig.cf;
  const T st = trig.st, ct = trig.ct;

  RigidStateDerivativeOf<T> dx;
  dx.r_dot = x.v_I;

  Vec3Of<T> force_I = u.F * thrust_axis_I(trig);
  force_I[2] -= p_.m * p_.g;
  if (o_.aero_drag) force_I += aero_force_I(p_, x.v_I, o_.wind_I);
  dx.v_dot = force_I / p_.m;

  // eta_dot = W^-1 zeta, rows of W^-1 written out: psi_dot = (c_th r - s_th p) / c_phi and
  // theta_dot = q - s_phi psi_dot follow from zeta = W eta_dot.
  const Vec3Of<T>& z = x.zeta_B;
  const T psi_dot = (ct * z[2] - st * z[0]) / cf;
  dx.eta_dot = Vec3Of<T>(ct * z[0] + st * z[2], z[1] - sf * psi_dot, psi_dot);

  const Vec3Of<T> I_diag(p_.Ixx, p_.Iyy, p_.Izz);
  Vec3Of<T> torque_B = u.tau_B - cross3(z, Vec3Of<T>(I_diag.cwiseProduct(z)));
  if (o_.gyroscopic) torque_B += gyro_torque_B(p_, z, w);
  if (o_.aero_drag) torque_B += aero_torque_B(p_, z);
  dx.zeta_dot = torque_B.cwiseQuotient(I_diag);
  return dx;
}

}  // namespace quadtune
