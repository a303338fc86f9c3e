#pragma once
// Disturbances of the perturbed cases (SPEC §2) [assumption: linear drag, the paper's
// referenced model is not available]:
//   f_aero   = -k1e (v - v_wind)
//   tau_aero = -diag(k2e, k3e, k4e) zeta
//   tau_gyro = -I_r (zeta x e_z) Omega_r,   Omega_r = -w1 + w2 - w3 + w4
#include "core/params.hpp"
#include "core/types.hpp"

namespace quadtune {

Vec3 aero_force_I(const QuadParams& p, const Vec3& v_I, const Vec3& wind_I);
Vec3 aero_torque_B(const QuadParams& p, const Vec3& zeta_B);
Vec3 gyro_torque_B(const QuadParams& p, const Vec3& zeta_B, const Vec4& w);

}  // namespace quadtune
