#include "tuner/benchmark/test_functions.hpp"

#include <cmath>
#include <stdexcept>

#include "core/join.hpp"
#include "core/types.hpp"

namespace quadtune {

namespace {

struct Domain {
  const char* name;
  double lower;
  double upper;
  int min_dim;
};

constexpr Domain kDomains[] = {
    {"sphere", -5.12, 5.12, 1},          {"rosenbrock", -5.0, 10.0, 2},
    {"ackley", -32.768, 32.768, 1},      {"rastrigin", -5.12, 5.12, 1},
    {"griewank", -600.0, 600.0, 1},      {"ellipsoid", -5.12, 5.12, 1},
};

double sphere(const Eigen::VectorXd& x) { return x.squaredNorm(); }

double rosenbrock(const Eigen::VectorXd& x) {
  double s = 0.0;
  for (Eigen::Index i = 0; i + 1 < x.size(); ++i) {
    const double a = x[i + 1] - x[i] * x[i];
    const double b = 1.0 - x[i];
    s += 100.0 * a * a + b * b;
  }
  return s;
}

double ackley(const Eigen::VectorXd& x) {
  const double d = static_cast<double>(x.size());
  double sq = 0.0;
  double cs = 0.0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    sq += x[i] * x[i];
    cs += std::cos(2.0 * kPi * x[i]);
  }
  // The value at 0 is 0 up to rounding; clamp so the "known minimum 0" holds exactly.
  const double f = -20.0 * std::exp(-0.2 * std::sqrt(sq / d)) - std::exp(cs / d) + 20.0 + std::exp(1.0);
  return f < 0.0 ? 0.0 : f;
}

double rastrigin(const Eigen::VectorXd& x) {
  double s = 10.0 * static_cast<double>(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) s += x[i] * x[i] - 10.0 * std::cos(2.0 * kPi * x[i]);
  return s;
}

double griewank(const Eigen::VectorXd& x) {
  double s = 0.0;
  double p = 1.0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    s += x[i] * x[i] / 4000.0;
    p *= std::cos(x[i] / std::sqrt(static_cast<double>(i + 1)));
  }
  return 1.0 + s - p;
}

/// Condition number 1e6: sum 10^(6 (i - 1) / (D - 1)) x_i^2 (D = 1: the sphere).
double ellipsoid(const Eigen::VectorXd& x) {
  const Eigen::Index d = x.size();
  double s = 0.0;
  for (Eigen::Index i = 0; i < d; ++i) {
    const double e = d > 1 ? 6.0 * static_cast<double>(i) / static_cast<double>(d - 1) : 0.0;
    s += std::pow(10.0, e) * x[i] * x[i];
  }
  return s;
}

}  // namespace

const std::vector<std::string>& test_function_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& d : kDomains) v.emplace_back(d.name);
    return v;
  }();
  return names;
}

TestFunction make_test_function(const std::string& name, int dim,
                                const std::optional<Eigen::VectorXd>& shift) {
  const Domain* dom = nullptr;
  for (const auto& d : kDomains)
    if (name == d.name) dom = &d;
  if (dom == nullptr) {
    throw std::invalid_argument("test function = " + name + ": expected one of " +
                                join(test_function_names()));
  }
  if (dim < dom->min_dim) {
    throw std::invalid_argument("test function " + name + ": dim = " + std::to_string(dim) +
                                ": must be at least " + std::to_string(dom->min_dim));
  }
  if (shift && shift->size() != dim) {
    throw std::invalid_argument("test function " + name + ": shift has " +
                                std::to_string(shift->size()) + " coordinates, dim is " +
                                std::to_string(dim));
  }
  TestFunction f;
  f.name = dom->name;
  f.dim = dim;
  f.lower = dom->lower;
  f.upper = dom->upper;
  f.shift = shift ? *shift : Eigen::VectorXd::Zero(dim);
  return f;
}

Eigen::VectorXd TestFunction::to_domain(const Eigen::VectorXd& unit) const {
  return (lower + (upper - lower) * unit.array()).matrix();
}

double TestFunction::at(const Eigen::VectorXd& x) const {
  const Eigen::VectorXd y = x - shift;
  if (name == "sphere") return sphere(y);
  if (name == "rosenbrock") return rosenbrock(y);
  if (name == "ackley") return ackley(y);
  if (name == "rastrigin") return rastrigin(y);
  if (name == "ellipsoid") return ellipsoid(y);
  return griewank(y);
}

Eigen::VectorXd TestFunction::minimizer() const {
  if (name == "rosenbrock") return shift + Eigen::VectorXd::Ones(dim);
  return shift;
}

}  // namespace quadtune
