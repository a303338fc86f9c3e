#pragma once
// The hypervolume indicator (Zitzler & Thiele 1998, "S metric"): the Lebesgue measure of the
// region that a set of points dominates and the reference point bounds, for minimisation,
//   HV(P, r) = vol( union_{p in P} [p_1, r_1) x ... x [p_m, r_m) ).
// Larger is better; it grows whenever a point enters that is not dominated by the set, which
// is why a multi-objective run records it per generation. Exact (no Monte Carlo), by the
// dimension m:
//   m = 1  r_1 - min p_1.
//   m = 2  sort by the first objective (then the second) and sweep: each point whose second
//          objective is below every earlier one adds the strip (r_1 - p_1) (y_min - p_2).
//          O(n log n).
//   m = 3  sweep over the third objective in increasing order, keeping the 2-D staircase of
//          the points seen so far (a std::map from first to second objective) and its area;
//          inserting a point updates the area by the part it adds and drops the stairs it
//          dominates, and the slab up to the next point's third objective (the last one: up to
//          r_3) adds area x thickness. O(n log n): each point enters and leaves the
//          staircase once. (The dimension-sweep of Fonseca, Paquete & López-Ibáñez 2006, in
//          its simplest form.)
//   m >= 4 slicing objectives (HSO, While, Hingston, Barone & Huband 2006): sort by the last
//          objective; between the i-th and the (i+1)-th value the slice is the (m-1)-dimensional
//          hypervolume of the first i points, down to the m = 3 sweep. O(n^(m-2) log n): meant
//          for small fronts (m = 4 with 2,000 points takes about a tenth of a second).
// Points that do not strictly dominate the reference (some p_k >= r_k, or NaN) add nothing
// and are ignored; dominated and duplicate points are allowed and add nothing either.
#include <span>
#include <vector>

namespace quadtune {

/// The hypervolume of `points` (each of size m = reference.size(), m >= 1) against
/// `reference`. Throws std::invalid_argument for an empty reference or a point of another size.
[[nodiscard]] double hypervolume(std::span<const std::vector<double>> points, std::span<const double> reference);

}  // namespace quadtune
