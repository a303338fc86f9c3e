#include "core/kinematics.hpp"

namespace quadtune {

Mat3 rotation_IB(const Vec3& eta) {
  const EulerTrig t(eta);
  const double sf = t.sf, cf = t.cf, st = t.st, ct = t.ct, ss = t.ss, cs = t.cs;
  Mat3 R;
  R.col(0) << cs * ct - sf * ss * st, ct * ss + cs * sf * st, -cf * st;
  R.col(1) << -cf * ss, cf * cs, sf;
  R.col(2) = thrust_axis_I(t);
  return R;
}

Mat3 euler_rate_matrix_inverse(const Vec3& eta) {
  const EulerTrig t(eta);
  // Column by column: the columns of W^-1 are what euler_rates() multiplies zeta_B's
  // entries by.
  Mat3 Wi;
  Wi.col(0) = euler_rates(t, Vec3::UnitX());
  Wi.col(1) = euler_rates(t, Vec3::UnitY());
  Wi.col(2) = euler_rates(t, Vec3::UnitZ());
  return Wi;
}

Mat3 euler_rate_matrix_partial(const Vec3& eta, int i) {
  const EulerTrig t(eta);
  const double sf = t.sf, cf = t.cf, st = t.st, ct = t.ct;
  Mat3 D = Mat3::Zero();
  if (i == 0) {
    D(0, 2) = sf * st;
    D(1, 2) = cf;
    D(2, 2) = -sf * ct;
  } else if (i == 1) {
    D(0, 0) = -st;
    D(0, 2) = -cf * ct;
    D(2, 0) = ct;
    D(2, 2) = -cf * st;
  }
  return D;
}

}  // namespace quadtune
