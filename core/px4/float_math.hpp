#pragma once
// The small float32 vector algebra the PX4 laws are written in. PX4's own matrix library fixes
// the order of every sum and that a division by a scalar is a multiplication by its reciprocal;
// the cascade is reproduced to float32 rounding only if the same orders are kept, so these are
// spelled out here instead of left to Eigen's expression templates.
#include <array>
#include <cmath>

namespace quadtune::px4 {

inline constexpr float kFltEpsilon = 1.1920929e-7f;
inline constexpr float kOneG = 9.80665f;
inline constexpr float kPi = 3.14159265358979323846f;

struct V3 {
  float x = 0.f, y = 0.f, z = 0.f;
  float& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
};

inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator-(V3 a) { return {-a.x, -a.y, -a.z}; }
inline V3 operator*(V3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }
inline V3 operator*(float s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline V3 emult(V3 a, V3 b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
inline float dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline float norm_squared(V3 a) { return dot(a, a); }
inline float norm(V3 a) { return std::sqrt(norm_squared(a)); }
/// PX4's matrix library divides by a scalar as a multiplication by its reciprocal.
inline V3 divided(V3 a, float s) { return a * (1.f / s); }
inline V3 normalized(V3 a) { return divided(a, norm(a)); }
inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline bool all_finite(V3 a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); }

/// Hamilton quaternion (w, x, y, z), body -> world.
struct Q4 {
  float w = 1.f, x = 0.f, y = 0.f, z = 0.f;
  float operator[](int i) const { return i == 0 ? w : (i == 1 ? x : (i == 2 ? y : z)); }
};

inline Q4 operator*(Q4 p, Q4 q) {
  return {p.w * q.w - p.x * q.x - p.y * q.y - p.z * q.z, p.w * q.x + p.x * q.w + p.y * q.z - p.z * q.y,
          p.w * q.y - p.x * q.z + p.y * q.w + p.z * q.x, p.w * q.z + p.x * q.y - p.y * q.x + p.z * q.w};
}
inline Q4 inverse(Q4 q) {
  // The conjugate over the squared norm, as PX4's inversed(); the norm of a unit quaternion
  // in float is not exactly one, and the law keeps that.
  const float n2 = q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z;
  return {q.w / n2, -q.x / n2, -q.y / n2, -q.z / n2};
}
inline Q4 normalized(Q4 q) {
  const float s = 1.f / std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  return {q.w * s, q.x * s, q.y * s, q.z * s};
}
/// The sign of the first component whose magnitude exceeds float epsilon makes it positive
/// (q and -q are the same rotation).
inline Q4 canonical(Q4 q) {
  for (int i = 0; i < 4; ++i) {
    if (std::fabs(q[i]) > kFltEpsilon) {
      const float s = q[i] < 0.f ? -1.f : 1.f;
      return {q.w * s, q.x * s, q.y * s, q.z * s};
    }
  }
  return q;
}
/// Third column of R(q): the body z axis in world axes.
inline V3 dcm_z(Q4 q) {
  const float a = q.w, b = q.x, c = q.y, d = q.z;
  return {2.f * (a * c + b * d), 2.f * (c * d - a * b), a * a - b * b - c * c + d * d};
}

/// Row-major 3x3 rotation in float.
using M3 = std::array<std::array<float, 3>, 3>;

/// The quaternion of a rotation matrix, branching on the trace and the largest diagonal entry
/// (the numerically safe choice of which component to take the root of).
inline Q4 quaternion_of(const M3& R) {
  Q4 q;
  float t = R[0][0] + R[1][1] + R[2][2];
  if (t > 0.f) {
    t = std::sqrt(1.f + t);
    q.w = 0.5f * t;
    t = 0.5f / t;
    q.x = (R[2][1] - R[1][2]) * t;
    q.y = (R[0][2] - R[2][0]) * t;
    q.z = (R[1][0] - R[0][1]) * t;
  } else if (R[0][0] > R[1][1] && R[0][0] > R[2][2]) {
    t = std::sqrt(1.f + R[0][0] - R[1][1] - R[2][2]);
    q.x = 0.5f * t;
    t = 0.5f / t;
    q.w = (R[2][1] - R[1][2]) * t;
    q.y = (R[1][0] + R[0][1]) * t;
    q.z = (R[0][2] + R[2][0]) * t;
  } else if (R[1][1] > R[2][2]) {
    t = std::sqrt(1.f - R[0][0] + R[1][1] - R[2][2]);
    q.y = 0.5f * t;
    t = 0.5f / t;
    q.w = (R[0][2] - R[2][0]) * t;
    q.x = (R[1][0] + R[0][1]) * t;
    q.z = (R[2][1] + R[1][2]) * t;
  } else {
    t = std::sqrt(1.f - R[0][0] - R[1][1] + R[2][2]);
    q.z = 0.5f * t;
    t = 0.5f / t;
    q.w = (R[1][0] - R[0][1]) * t;
    q.x = (R[0][2] + R[2][0]) * t;
    q.y = (R[2][1] + R[1][2]) * t;
  }
  return q;
}

inline float clampf(float v, float lo, float hi) { return std::fmin(std::fmax(v, lo), hi); }
/// PX4's radians(): degrees times (pi / 180), both in float.
inline float radians(float degrees) { return degrees * (kPi / 180.f); }

}  // namespace quadtune::px4
