#include "core/disturbance.hpp"

namespace quadtune {

Vec3 aero_force_I(const QuadParams& p, const Vec3& v_I, const Vec3& wind_I) {
  return -p.k1e * (v_I - wind_I);
}

Vec3 aero_torque_B(const QuadParams& p, const Vec3& zeta_B) {
  return -Vec3(p.k2e, p.k3e, p.k4e).cwiseProduct(zeta_B);
}

Vec3 gyro_torque_B(const QuadParams& p, const Vec3& zeta_B, const Vec4& w) {
  const double omega_r = -w[0] + w[1] - w[2] + w[3];
  // zeta x e_z = (q, -p, 0).
  return -p.I_r * omega_r * Vec3(zeta_B[1], -zeta_B[0], 0.0);
}

}  // namespace quadtune
