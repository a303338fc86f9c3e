#pragma once
// Multi-objective test problems for checking NSGA-II and for the benchmark, on the unit cube
// [0, 1]^n (CONSTR maps it to its own box). All minimise.
//
//   zdt1  (Zitzler, Deb & Thiele 2000) n = 30: f1 = x1, g = 1 + 9 sum_{i>=2} x_i / (n - 1),
//         f2 = g (1 - sqrt(f1 / g)). Front (g = 1): f2 = 1 - sqrt(f1), convex.
//   zdt2  as zdt1 with f2 = g (1 - (f1 / g)^2). Front: f2 = 1 - f1^2, concave.
//   zdt3  as zdt1 with f2 = g (1 - sqrt(f1 / g) - (f1 / g) sin(10 pi f1)). Front: the
//         non-dominated part of f2 = 1 - sqrt(f1) - f1 sin(10 pi f1), five disconnected pieces.
//   dtlz2 (Deb, Thiele, Laumanns & Zitzler 2002) m objectives, n >= m variables (default
//         m = 3, n = 12): g = sum_{i>=m} (x_i - 1/2)^2, with t_j = x_j pi / 2,
//           f_1 = (1 + g) cos t_1 ... cos t_{m-1},
//           f_k = (1 + g) cos t_1 ... cos t_{m-k} sin t_{m-k+1}  (k = 2..m).
//         Front (g = 0): the unit sphere's positive orthant, sum f_k^2 = 1.
//   constr (Deb et al. 2002, NSGA-II paper, table VI) n = 2, x1 = 0.1 + 0.9 u1 in [0.1, 1],
//         x2 = 5 u2 in [0, 5]: f1 = x1, f2 = (1 + x2) / x1, subject to
//         c1 = x2 + 9 x1 - 6 >= 0 and c2 = -x2 + 9 x1 - 1 >= 0. Violation = sum of
//         max(0, -c_j). Front: f1 in [7/18, 2/3], f2 = (7 - 9 f1) / f1 (on c1 = 0), then
//         f1 in [2/3, 1], f2 = 1 / f1 (x2 = 0). A uniform point is feasible with probability
//         about 0.52, so constrained domination matters from the first generation.
//
// Every problem but constr is feasible everywhere (violation 0).
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tuner/pareto/pareto_optimizer.hpp"

namespace quadtune {

struct MoTestProblem {
  std::string name;
  int dim = 0;
  int objectives = 0;
  /// The score of one unit-cube point.
  std::function<PointScore(const Eigen::VectorXd& unit)> evaluate;
  /// About `n` points of the true Pareto front (objective vectors): the 2-objective problems
  /// n points evenly spaced in f1 (zdt3: the non-dominated ones of n points of its curve,
  /// about a quarter); dtlz2 the largest simplex lattice of at most n weights (at least the m
  /// unit vectors), projected onto the sphere.
  std::function<std::vector<std::vector<double>>(std::size_t n)> sample_front;

  /// The problem as a ScoreObjective: each point of a batch evaluated in turn.
  [[nodiscard]] ScoreObjective objective() const;
};

/// Throws std::invalid_argument for n < 2.
[[nodiscard]] MoTestProblem zdt1(int n = 30);
[[nodiscard]] MoTestProblem zdt2(int n = 30);
[[nodiscard]] MoTestProblem zdt3(int n = 30);
/// Throws std::invalid_argument unless m >= 2 and n >= m.
[[nodiscard]] MoTestProblem dtlz2(int n = 12, int m = 3);
[[nodiscard]] MoTestProblem constr();

/// "zdt1", "zdt2", "zdt3", "dtlz2", "constr".
[[nodiscard]] const std::vector<std::string>& mo_test_problem_names();
/// The problem of that name with its default sizes; throws std::invalid_argument for another name.
[[nodiscard]] MoTestProblem make_mo_test_problem(const std::string& name);

}  // namespace quadtune
