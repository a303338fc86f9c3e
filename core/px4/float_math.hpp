#pragma once
// The small float32 vector algebra the PX4 laws are written in. PX4's own matrix library fixes
// the order of every sum and that a division by a scalar is a multiplication by its reciprocal;
// the cascade is reproduced to float32 rounding only if the same orders are kept, so these are
// spelled out here instead of left to Eigen's expression templates.
//
// Every type and function is generic over its float type F: float for one run, Lanes<W, float>
// for W runs in lockstep (docs/model.md#simulations-in-lanes). A branch on data is a select()
// of both sides, so each lane computes exactly the bits of its scalar run.
#include <array>
#include <cmath>

#include "core/px4/lane_math.hpp"

namespace quadtune::px4 {

// The scalar and lane selects beside the vector ones below (a name declared here would hide them).
using quadtune::select;

inline constexpr float kFltEpsilon = 1.1920929e-7f;
inline constexpr float kOneG = 9.80665f;
inline constexpr float kPi = 3.14159265358979323846f;

template <class F>
struct Vec3 {
  F x = 0.f, y = 0.f, z = 0.f;
  F& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  F operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
};
using V3 = Vec3<float>;

template <class F>
inline Vec3<F> operator+(Vec3<F> a, Vec3<F> b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
template <class F>
inline Vec3<F> operator-(Vec3<F> a, Vec3<F> b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
template <class F>
inline Vec3<F> operator-(Vec3<F> a) { return {-a.x, -a.y, -a.z}; }
template <class F>
inline Vec3<F> operator*(Vec3<F> a, std::type_identity_t<F> s) { return {a.x * s, a.y * s, a.z * s}; }
template <class F>
inline Vec3<F> operator*(std::type_identity_t<F> s, Vec3<F> a) { return {s * a.x, s * a.y, s * a.z}; }
template <class F>
inline Vec3<F> emult(Vec3<F> a, Vec3<F> b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
template <class F>
inline F dot(Vec3<F> a, Vec3<F> b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class F>
inline F norm_squared(Vec3<F> a) { return dot(a, a); }
template <class F>
inline F norm(Vec3<F> a) { return sqrt_of(norm_squared(a)); }
/// PX4's matrix library divides by a scalar as a multiplication by its reciprocal.
template <class F>
inline Vec3<F> divided(Vec3<F> a, F s) { return a * (F(1.f) / s); }
template <class F>
inline Vec3<F> normalized(Vec3<F> a) { return divided(a, norm(a)); }
template <class F>
inline Vec3<F> cross(Vec3<F> a, Vec3<F> b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class F>
inline Mask<F> all_finite(Vec3<F> a) { return finite_of(a.x) && finite_of(a.y) && finite_of(a.z); }
/// Each component from a where m is set, from b elsewhere.
template <class F>
inline Vec3<F> select(Mask<F> m, Vec3<F> a, Vec3<F> b) {
  return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)};
}

/// Hamilton quaternion (w, x, y, z), body -> world.
template <class F>
struct Quat {
  F w = 1.f, x = 0.f, y = 0.f, z = 0.f;
  F operator[](int i) const { return i == 0 ? w : (i == 1 ? x : (i == 2 ? y : z)); }
};
using Q4 = Quat<float>;

template <class F>
inline Quat<F> operator*(Quat<F> p, Quat<F> q) {
  return {p.w * q.w - p.x * q.x - p.y * q.y - p.z * q.z, p.w * q.x + p.x * q.w + p.y * q.z - p.z * q.y,
          p.w * q.y - p.x * q.z + p.y * q.w + p.z * q.x, p.w * q.z + p.x * q.y - p.y * q.x + p.z * q.w};
}
template <class F>
inline Quat<F> inverse(Quat<F> q) {
  // The conjugate over the squared norm, as PX4's inversed(); the norm of a unit quaternion
  // in float is not exactly one, and the law keeps that.
  const F n2 = q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z;
  return {q.w / n2, -q.x / n2, -q.y / n2, -q.z / n2};
}
template <class F>
inline Quat<F> normalized(Quat<F> q) {
  const F s = F(1.f) / sqrt_of(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  return {q.w * s, q.x * s, q.y * s, q.z * s};
}
template <class F>
inline Quat<F> select(Mask<F> m, Quat<F> a, Quat<F> b) {
  return {select(m, a.w, b.w), select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)};
}
/// The sign of the first component whose magnitude exceeds float epsilon makes it positive
/// (q and -q are the same rotation). Multiplying by +1 keeps every bit, so the quaternion with
/// no such component and the positive ones come out unchanged.
template <class F>
inline Quat<F> canonical(Quat<F> q) {
  F s = 1.f;
  Mask<F> decided = mask_all<F>(false);
  for (int i = 0; i < 4; ++i) {
    const Mask<F> here = !decided && abs_of(q[i]) > F(kFltEpsilon);
    s = select(here && q[i] < F(0.f), F(-1.f), s);
    decided = decided || here;
  }
  return {q.w * s, q.x * s, q.y * s, q.z * s};
}
/// Third column of R(q): the body z axis in world axes.
template <class F>
inline Vec3<F> dcm_z(Quat<F> q) {
  const F a = q.w, b = q.x, c = q.y, d = q.z;
  return {F(2.f) * (a * c + b * d), F(2.f) * (c * d - a * b), a * a - b * b - c * c + d * d};
}

/// Row-major 3x3 rotation in float.
template <class F>
using Mat3 = std::array<std::array<F, 3>, 3>;
using M3 = Mat3<float>;

/// The quaternion of a rotation matrix, branching on the trace and the largest diagonal entry
/// (the numerically safe choice of which component to take the root of). All four branches are
/// computed and the chosen one selected; a root of a negative number in a branch not taken is
/// a NaN that never reaches the result.
template <class F>
inline Quat<F> quaternion_of(const Mat3<F>& R) {
  const F tr = R[0][0] + R[1][1] + R[2][2];
  const Mask<F> by_w = tr > F(0.f);
  const Mask<F> by_x = !by_w && R[0][0] > R[1][1] && R[0][0] > R[2][2];
  const Mask<F> by_y = !by_w && !by_x && R[1][1] > R[2][2];
  Quat<F> qw, qx, qy, qz;
  F t = sqrt_of(F(1.f) + tr);
  qw.w = F(0.5f) * t;
  t = F(0.5f) / t;
  qw.x = (R[2][1] - R[1][2]) * t;
  qw.y = (R[0][2] - R[2][0]) * t;
  qw.z = (R[1][0] - R[0][1]) * t;
  t = sqrt_of(F(1.f) + R[0][0] - R[1][1] - R[2][2]);
  qx.x = F(0.5f) * t;
  t = F(0.5f) / t;
  qx.w = (R[2][1] - R[1][2]) * t;
  qx.y = (R[1][0] + R[0][1]) * t;
  qx.z = (R[0][2] + R[2][0]) * t;
  t = sqrt_of(F(1.f) - R[0][0] + R[1][1] - R[2][2]);
  qy.y = F(0.5f) * t;
  t = F(0.5f) / t;
  qy.w = (R[0][2] - R[2][0]) * t;
  qy.x = (R[1][0] + R[0][1]) * t;
  qy.z = (R[2][1] + R[1][2]) * t;
  t = sqrt_of(F(1.f) - R[0][0] - R[1][1] + R[2][2]);
  qz.z = F(0.5f) * t;
  t = F(0.5f) / t;
  qz.w = (R[1][0] - R[0][1]) * t;
  qz.x = (R[0][2] + R[2][0]) * t;
  qz.y = (R[2][1] + R[1][2]) * t;
  return select(by_w, qw, select(by_x, qx, select(by_y, qy, qz)));
}

/// PX4's radians(): degrees times (pi / 180), both in float.
template <class F>
inline F radians(F degrees) { return degrees * F(kPi / 180.f); }

}  // namespace quadtune::px4
