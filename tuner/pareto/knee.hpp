#pragma once
// The knee of a front: the one point to offer when the user does not choose.
//
// Rule (distance from the extremes' hyperplane; Das, "On characterizing the 'knee' of the
// Pareto curve based on normal-boundary intersection", Struct. Optim. 18, 1999, and the
// family Deb & Gupta, "Understanding knee points in bicriteria problems and their
// implications as preferred solution principles", Eng. Optim. 43(11), 2011, review):
//   1. normalise each objective by the front's own ideal and nadir,
//        u_k = (f_k - min_k) / (max_k - min_k)  in [0, 1]  (an objective constant on the front: u_k = 0);
//   2. the knee is the point of smallest sum_k u_k; ties: the lowest index.
// Why: after normalisation the extremes of a 2-D front are (0, 1) and (1, 0), the chord
// joining them is u_1 + u_2 = 1, and a point's distance below it is (1 - u_1 - u_2) / sqrt(2):
// the smallest sum is the point farthest below the chord, where giving up a little of one
// objective buys the most of the other. In m objectives the plane sum u_k = 1 passes through
// the unit points e_k (where each objective alone is at its worst and the others at their
// best) and the same sum measures the distance below it. The normalisation makes the choice
// independent of the objectives' units (watts against metres), and it uses nothing but the
// front, so the same front always gives the same knee.
// On a concave front (every point above that plane, like DTLZ2's sphere) the smallest sum
// is at an extreme: such a front has no knee in this sense, and the rule says so by
// returning the first extreme.
#include <cstddef>
#include <span>
#include <vector>

namespace quadtune {

/// Index into `front` (each entry: m objectives, all finite) of its knee point. Throws
/// std::invalid_argument for an empty front, entries of different sizes or a non-finite value.
[[nodiscard]] std::size_t knee_point(std::span<const std::vector<double>> front);

}  // namespace quadtune
