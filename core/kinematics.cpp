#include "core/kinematics.hpp"

#include <cmath>

namespace quadtune {

Mat3 rotation_IB(const Vec3& eta) {
  const double sf = std::sin(eta[0]), cf = std::cos(eta[0]);
  const double st = std::sin(eta[1]), ct = std::cos(eta[1]);
  const double ss = std::sin(eta[2]), cs = std::cos(eta[2]);
  Mat3 R;
  R << cs * ct - sf * ss * st, -cf * ss, cs * st + ct * sf * ss,
       ct * ss + cs * sf * st,  cf * cs, ss * st - ct * sf * cs,
       -cf * st,                sf,      cf * ct;
  return R;
}

Vec3 thrust_axis_I(const Vec3& eta) {
  const double sf = std::sin(eta[0]), cf = std::cos(eta[0]);
  const double st = std::sin(eta[1]), ct = std::cos(eta[1]);
  const double ss = std::sin(eta[2]), cs = std::cos(eta[2]);
  return Vec3(cs * st + ct * sf * ss, ss * st - ct * sf * cs, cf * ct);
}

Mat3 euler_rate_matrix(const Vec3& eta) {
  const double sf = std::sin(eta[0]), cf = std::cos(eta[0]);
  const double st = std::sin(eta[1]), ct = std::cos(eta[1]);
  Mat3 W;
  W << ct, 0.0, -cf * st,
       0.0, 1.0, sf,
       st, 0.0, cf * ct;
  return W;
}

Mat3 euler_rate_matrix_inverse(const Vec3& eta) {
  const double sf = std::sin(eta[0]), cf = std::cos(eta[0]);
  const double st = std::sin(eta[1]), ct = std::cos(eta[1]);
  Mat3 Wi;
  Wi << ct, 0.0, st,
        sf * st / cf, 1.0, -sf * ct / cf,
        -st / cf, 0.0, ct / cf;
  return Wi;
}

Mat3 euler_rate_matrix_partial(const Vec3& eta, int i) {
  const double sf = std::sin(eta[0]), cf = std::cos(eta[0]);
  const double st = std::sin(eta[1]), ct = std::cos(eta[1]);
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

Mat3 euler_rate_matrix_dot(const Vec3& eta, const Vec3& eta_dot) {
  const double sf = std::sin(eta[0]), cf = std::cos(eta[0]);
  const double st = std::sin(eta[1]), ct = std::cos(eta[1]);
  const double fd = eta_dot[0], td = eta_dot[1];
  Mat3 Wd;
  Wd << -st * td, 0.0, sf * st * fd - cf * ct * td,
        0.0, 0.0, cf * fd,
        ct * td, 0.0, -sf * ct * fd - cf * st * td;
  return Wd;
}

}  // namespace quadtune
