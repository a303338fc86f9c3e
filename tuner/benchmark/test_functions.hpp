#pragma once
// Benchmark functions for checking the optimizers (Jamil & Yang 2013, "A literature survey
// of benchmark functions for global optimization problems"), on their usual domains and
// evaluated from the unit cube: x = lower + u (upper - lower) in every coordinate. Every one
// has minimum 0, at x* = shift (Rosenbrock: at shift + 1).
//
//   sphere      sum x_i^2                                                [-5.12, 5.12]
//   rosenbrock  sum_{i<D} 100 (x_{i+1} - x_i^2)^2 + (1 - x_i)^2, D >= 2  [-5, 10]
//   ackley      -20 exp(-0.2 sqrt(mean x_i^2)) - exp(mean cos 2 pi x_i) + 20 + e
//                                                                        [-32.768, 32.768]
//   rastrigin   10 D + sum x_i^2 - 10 cos 2 pi x_i                       [-5.12, 5.12]
//   griewank    1 + sum x_i^2 / 4000 - prod cos(x_i / sqrt(i))           [-600, 600]
//   ellipsoid   sum 10^(6 (i - 1) / (D - 1)) x_i^2, condition 1e6        [-5.12, 5.12]
//
// With no shift the minimum of all but Rosenbrock sits at the centre of the domain, the
// first point DIRECT samples; `shift` moves it (the function is f(x - shift)).
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace quadtune {

struct TestFunction {
  std::string name;
  int dim = 0;
  double lower = 0.0;  ///< domain, the same in every coordinate
  double upper = 0.0;
  Eigen::VectorXd shift;  ///< size dim; the function is evaluated at x - shift

  /// Domain point of a unit-cube point.
  [[nodiscard]] Eigen::VectorXd to_domain(const Eigen::VectorXd& unit) const;
  /// f at a domain point.
  [[nodiscard]] double at(const Eigen::VectorXd& x) const;
  /// f at a unit-cube point (what the optimizers call).
  [[nodiscard]] double operator()(const Eigen::VectorXd& unit) const { return at(to_domain(unit)); }
  /// The minimiser, in domain coordinates (f = 0 there).
  [[nodiscard]] Eigen::VectorXd minimizer() const;
};

/// "sphere", "rosenbrock", "ackley", "rastrigin", "griewank", "ellipsoid".
[[nodiscard]] const std::vector<std::string>& test_function_names();

/// Throws std::invalid_argument for an unknown name, dim < 1 (Rosenbrock: < 2) or a shift of
/// the wrong size. Default shift: zero.
[[nodiscard]] TestFunction make_test_function(const std::string& name, int dim,
                                              const std::optional<Eigen::VectorXd>& shift = std::nullopt);

}  // namespace quadtune
