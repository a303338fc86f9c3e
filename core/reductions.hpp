#pragma once
// Sums, dot products and norms of the hot loop's small vectors, written out in one fixed order.
// Eigen reduces a double vector in the order of its SIMD packets and a vector of any other
// scalar in another order; the lane path (core/lanes.hpp) needs every lane to add in the
// scalar path's order, so both use these. The order is the one Eigen's SSE2 packets give for
// doubles (pairs first), which the scalar results were computed with.
#include "core/lanes.hpp"
#include "core/types.hpp"

namespace quadtune {

template <class T>
inline T sum3(const Vec3Of<T>& a) {
  return (a[0] + a[1]) + a[2];
}
template <class T>
inline T sum4(const Vec4Of<T>& a) {
  return (a[0] + a[2]) + (a[1] + a[3]);
}
template <class T>
inline T dot3(const Vec3Of<T>& a, const Vec3Of<T>& b) {
  return (a[0] * b[0] + a[1] * b[1]) + a[2] * b[2];
}
template <class T>
inline T squared_norm3(const Vec3Of<T>& a) {
  return dot3(a, a);
}
template <class T>
inline T squared_norm4(const Vec4Of<T>& a) {
  return (a[0] * a[0] + a[2] * a[2]) + (a[1] * a[1] + a[3] * a[3]);
}
template <class T>
inline T norm3(const Vec3Of<T>& a) {
  return sqrt_of(squared_norm3(a));
}
/// The largest entry (exact in any order when no entry is NaN, as here: currents are finite).
template <class T>
inline T max_coeff4(const Vec4Of<T>& a) {
  return max_of(max_of(a[0], a[2]), max_of(a[1], a[3]));
}
/// The cross product in Eigen's order of products.
template <class T>
inline Vec3Of<T> cross3(const Vec3Of<T>& a, const Vec3Of<T>& b) {
  return Vec3Of<T>(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]);
}

}  // namespace quadtune
