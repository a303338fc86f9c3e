#pragma once
// Disturbances of the perturbed cases (docs/model.md#2-plant) [assumption: linear drag, the paper's
// referenced model is not available]:
//   f_aero   = -k1e (v - v_wind)
//   tau_aero = -diag(k2e, k3e, k4e) zeta
//   tau_gyro = -I_r (zeta x e_z) Omega_r,   Omega_r = -w1 + w2 - w3 + w4
#include <type_traits>

#include "core/params.hpp"
#include "core/types.hpp"

namespace quadtune {

// Inline: every solver stage of a perturbed run.
template <class T>
inline Vec3Of<T> aero_force_I(const QuadParamsOf<T>& p, const std::type_identity_t<Vec3Of<T>>& v_I,
                              const std::type_identity_t<Vec3Of<T>>& wind_I) {
  return -p.k1e * (v_I - wind_I);
}

template <class T>
inline Vec3Of<T> aero_torque_B(const QuadParamsOf<T>& p,
                               const std::type_identity_t<Vec3Of<T>>& zeta_B) {
  return -Vec3Of<T>(p.k2e, p.k3e, p.k4e).cwiseProduct(zeta_B);
}

template <class T>
inline Vec3Of<T> gyro_torque_B(const QuadParamsOf<T>& p,
                               const std::type_identity_t<Vec3Of<T>>& zeta_B,
                               const std::type_identity_t<Vec4Of<T>>& w) {
  const T omega_r = -w[0] + w[1] - w[2] + w[3];
  // zeta x e_z = (q, -p, 0).
  return -p.I_r * omega_r * Vec3Of<T>(zeta_B[1], -zeta_B[0], T(0.0));
}

}  // namespace quadtune
