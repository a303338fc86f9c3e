#include "tuner/benchmark/mo_test_functions.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/join.hpp"
#include "core/types.hpp"

namespace quadtune {

namespace {

enum class ZdtShape { Convex, Concave, Disconnected };

double zdt_h(ZdtShape shape, double f1, double g) {
  const double r = f1 / g;
  switch (shape) {
    case ZdtShape::Convex: return 1.0 - std::sqrt(r);
    case ZdtShape::Concave: return 1.0 - r * r;
    case ZdtShape::Disconnected: return 1.0 - std::sqrt(r) - r * std::sin(10.0 * kPi * f1);
  }
  return 0.0;
}

MoTestProblem make_zdt(const char* name, ZdtShape shape, int n) {
  if (n < 2) throw std::invalid_argument(std::string(name) + ": n = " + std::to_string(n) + ": must be at least 2");
  MoTestProblem p;
  p.name = name;
  p.dim = n;
  p.objectives = 2;
  p.evaluate = [shape, n](const Eigen::VectorXd& x) {
    double s = 0.0;
    for (int i = 1; i < n; ++i) s += x[i];
    const double g = 1.0 + 9.0 * s / (n - 1);
    const double f1 = x[0];
    return PointScore{{f1, g * zdt_h(shape, f1, g)}, 0.0};
  };
  p.sample_front = [shape](std::size_t count) {
    std::vector<std::vector<double>> curve;
    const std::size_t k = std::max<std::size_t>(count, 2);
    for (std::size_t i = 0; i < k; ++i) {
      const double f1 = static_cast<double>(i) / static_cast<double>(k - 1);
      curve.push_back({f1, zdt_h(shape, f1, 1.0)});
    }
    if (shape != ZdtShape::Disconnected) return curve;
    // The curve's rising parts are dominated: in f1 order, keep the points below all before.
    std::vector<std::vector<double>> front;
    double y_min = std::numeric_limits<double>::infinity();
    for (auto& pt : curve) {
      if (pt[1] < y_min) {
        y_min = pt[1];
        front.push_back(pt);
      }
    }
    return front;
  };
  return p;
}

/// The compositions of h into m non-negative parts, in lexicographic order.
void simplex_lattice(int m, int h, std::vector<int>& part, std::vector<std::vector<int>>& out) {
  if (static_cast<int>(part.size()) == m - 1) {
    part.push_back(h);
    out.push_back(part);
    part.pop_back();
    return;
  }
  for (int i = 0; i <= h; ++i) {
    part.push_back(i);
    simplex_lattice(m, h - i, part, out);
    part.pop_back();
  }
}

double lattice_size(int m, int h) {  // C(h + m - 1, m - 1)
  double c = 1.0;
  for (int i = 1; i < m; ++i) c = c * (h + i) / i;
  return c;
}

}  // namespace

ScoreObjective MoTestProblem::objective() const {
  return [f = evaluate](const std::vector<Eigen::VectorXd>& points, std::vector<PointScore>& scores) {
    for (std::size_t i = 0; i < points.size(); ++i) scores[i] = f(points[i]);
  };
}

MoTestProblem zdt1(int n) { return make_zdt("zdt1", ZdtShape::Convex, n); }
MoTestProblem zdt2(int n) { return make_zdt("zdt2", ZdtShape::Concave, n); }
MoTestProblem zdt3(int n) { return make_zdt("zdt3", ZdtShape::Disconnected, n); }

MoTestProblem dtlz2(int n, int m) {
  if (m < 2 || n < m) {
    throw std::invalid_argument("dtlz2: n = " + std::to_string(n) + ", m = " + std::to_string(m) +
                                ": must have m >= 2 objectives and n >= m variables");
  }
  MoTestProblem p;
  p.name = "dtlz2";
  p.dim = n;
  p.objectives = m;
  p.evaluate = [n, m](const Eigen::VectorXd& x) {
    double g = 0.0;
    for (int i = m - 1; i < n; ++i) g += (x[i] - 0.5) * (x[i] - 0.5);
    PointScore s;
    s.objectives.assign(static_cast<std::size_t>(m), 1.0 + g);
    for (int k = 0; k < m; ++k) {  // objective k + 1 of the header's formula
      for (int j = 0; j < m - 1 - k; ++j) s.objectives[k] *= std::cos(x[j] * kPi / 2.0);
      if (k > 0) s.objectives[k] *= std::sin(x[m - 1 - k] * kPi / 2.0);
    }
    return s;
  };
  p.sample_front = [m](std::size_t count) {
    int h = 1;
    while (lattice_size(m, h + 1) <= static_cast<double>(count)) ++h;
    std::vector<std::vector<int>> weights;
    std::vector<int> part;
    simplex_lattice(m, h, part, weights);
    std::vector<std::vector<double>> front;
    front.reserve(weights.size());
    for (const auto& w : weights) {
      double norm = 0.0;
      for (int v : w) norm += static_cast<double>(v) * v;
      norm = std::sqrt(norm);
      std::vector<double> f;
      for (int v : w) f.push_back(v / norm);
      front.push_back(std::move(f));
    }
    return front;
  };
  return p;
}

MoTestProblem constr() {
  MoTestProblem p;
  p.name = "constr";
  p.dim = 2;
  p.objectives = 2;
  p.evaluate = [](const Eigen::VectorXd& u) {
    const double x1 = 0.1 + 0.9 * u[0];
    const double x2 = 5.0 * u[1];
    const double c1 = x2 + 9.0 * x1 - 6.0;
    const double c2 = -x2 + 9.0 * x1 - 1.0;
    return PointScore{{x1, (1.0 + x2) / x1}, std::max(0.0, -c1) + std::max(0.0, -c2)};
  };
  p.sample_front = [](std::size_t count) {
    std::vector<std::vector<double>> front;
    const std::size_t k = std::max<std::size_t>(count, 2);
    const double lo = 7.0 / 18.0;
    for (std::size_t i = 0; i < k; ++i) {
      const double f1 = lo + (1.0 - lo) * static_cast<double>(i) / static_cast<double>(k - 1);
      front.push_back({f1, f1 <= 2.0 / 3.0 ? (7.0 - 9.0 * f1) / f1 : 1.0 / f1});
    }
    return front;
  };
  return p;
}

const std::vector<std::string>& mo_test_problem_names() {
  static const std::vector<std::string> names{"zdt1", "zdt2", "zdt3", "dtlz2", "constr"};
  return names;
}

MoTestProblem make_mo_test_problem(const std::string& name) {
  if (name == "zdt1") return zdt1();
  if (name == "zdt2") return zdt2();
  if (name == "zdt3") return zdt3();
  if (name == "dtlz2") return dtlz2();
  if (name == "constr") return constr();
  throw std::invalid_argument("multi-objective test problem \"" + name + "\": unknown; expected " +
                              join(mo_test_problem_names()));
}

}  // namespace quadtune
