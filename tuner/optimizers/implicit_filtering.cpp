#include "tuner/optimizers/implicit_filtering.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/schema.hpp"

namespace quadtune {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Slope and curvature at 0 of the parabola through (a, fa), (0, f0), (b, fb), a != b, both != 0.
void parabola(double a, double fa, double f0, double b, double fb, double& slope, double& curvature) {
  // Divided differences: [0, a] and [0, b], then the second one.
  const double da = (fa - f0) / a, db = (fb - f0) / b;
  curvature = 2.0 * (db - da) / (b - a);
  slope = da - 0.5 * curvature * a;
}

}  // namespace

const schema::Schema<ImplicitFilteringOptions>& implicit_filtering_options_schema() {
  using namespace schema;
  using O = ImplicitFilteringOptions;
  static const Schema<O> s{
      "implicit_filtering",
      {
          number("scale", &O::scale, in_range({0.0, false}, {0.5, true}), "",
                 "first stencil scale, unit-cube coordinates (a stencil point is at most half the box away)"),
          number("min_scale", &O::min_scale, positive(), "", "the run ends when the stencil scale falls below this"),
          integer("line_points", &O::line_points, at_least(1), "steps tried along the model step per iteration"),
          integer("batch", &O::batch, non_negative("(0 = a whole stencil at once)"), "points per objective call"),
          integer("block", &O::block, non_negative("(0 = every coordinate in each stencil)"),
                  "coordinates per stencil, taken in turn"),
      },
      {}};  // no rule across fields
  return s;
}

std::optional<std::string> ImplicitFilteringOptions::validate() const {
  return implicit_filtering_options_schema().validate(*this);
}

ImplicitFiltering::ImplicitFiltering(ImplicitFilteringOptions options) : options_(options) {
  if (auto err = options_.validate()) throw std::invalid_argument(*err);
}

OptimizerResult ImplicitFiltering::minimize(const BatchObjective& objective, int dim,
                                            const std::optional<Eigen::VectorXd>& x0_unit, const StopCriteria& stop,
                                            const RunHooks& hooks) {
  check_minimize_arguments(dim, x0_unit, stop);
  OptimizerResult result;
  result.best_cost = kInf;
  RunMonitor monitor(stop, hooks);
  const long budget = stop.max_evaluations;
  // The size a batch of `want` points gets: cut to what the budget leaves.
  const auto fit = [&](long want) {
    return budget > 0 ? std::min(want, budget - result.evaluations) : want;
  };

  const char* stage = "the objective";
  std::optional<StopReason> reason;
  std::vector<Eigen::VectorXd> points;
  std::vector<double> costs;
  std::vector<Eigen::VectorXd> chunk;
  std::vector<double> chunk_costs;
  // Evaluates `points` (in batches of at most options_.batch), keeps the best seen, records.
  const auto evaluate = [&](long generation) {
    stage = "the objective";
    costs.resize(points.size());
    const std::size_t per = options_.batch > 0 ? static_cast<std::size_t>(options_.batch) : points.size();
    for (std::size_t from = 0; from < points.size(); from += per) {
      const auto first = points.begin() + static_cast<std::ptrdiff_t>(from);
      chunk.assign(first, first + static_cast<std::ptrdiff_t>(std::min(per, points.size() - from)));
      evaluate_batch(objective, chunk, chunk_costs, result);
      std::copy(chunk_costs.begin(), chunk_costs.end(), costs.begin() + static_cast<std::ptrdiff_t>(from));
    }
    keep_best(points, costs, result);
    stage = "the on_batch hook";
    monitor.record(result, generation, costs);
    stage = "the should_stop hook";
  };

  try {
    Eigen::VectorXd x = x0_unit ? *x0_unit : Eigen::VectorXd::Constant(dim, 0.5);
    points.assign(1, x);
    evaluate(0);
    double f = costs[0];
    // Each coordinate's stencil scale, halved on its own when neither of its two stencil points
    // beats the centre.
    std::vector<double> h(static_cast<std::size_t>(dim), options_.scale);
    const int block = options_.block > 0 ? std::min(options_.block, dim) : dim;
    const int blocks = (dim + block - 1) / block;
    // The coordinates in block order, cut into blocks of `block`: first every blocks-th together
    // (a gain vector lists one kind for each axis in a row, so a block mixes kinds and axes),
    // then, after each cycle through the blocks, sorted by how far each moved in it, largest
    // first (Subplex's rule: the coordinates that are moving go together).
    std::vector<int> order;
    for (int b = 0; b < blocks; ++b)
      for (int i = b; i < dim; i += blocks) order.push_back(i);
    int next_block = 0;
    long iterations = 0;
    Eigen::VectorXd x_cycle = x;
    std::vector<double> lo(dim), hi(dim);  // each coordinate's stencil offsets
    std::vector<bool> failed;  // per coordinate of this iteration's block
    Eigen::VectorXd step(dim), x_prev(dim);
    bool have_prev = false;
    while (!(reason = monitor.check(result, true, 1))) {
      if (*std::max_element(h.begin(), h.end()) < options_.min_scale) {
        reason = StopReason::Converged;
        result.message = "implicit filtering: stencil scale below " + std::to_string(options_.min_scale);
        break;
      }
      // This iteration's coordinates, order[c0, c1); a block whose scales are all below
      // min_scale is passed over.
      if (next_block == 0 && iterations > 0 && blocks > 1) {
        const Eigen::VectorXd moved = (x - x_cycle).cwiseAbs();
        std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return moved[a] > moved[b]; });
        x_cycle = x;
      }
      ++iterations;
      int c0 = 0, c1 = dim;
      for (int tries = 0; tries < blocks; ++tries) {
        c0 = next_block * block;
        c1 = std::min(dim, c0 + block);
        next_block = (next_block + 1) % blocks;
        double largest = 0.0;
        for (int j = c0; j < c1; ++j) largest = std::max(largest, h[static_cast<std::size_t>(order[j])]);
        if (largest >= options_.min_scale) break;
      }
      // Stencil: -h and +h, or two points inside at a face.
      points.clear();
      for (int j = c0; j < c1; ++j) {
        const int i = order[j];
        const double hi_ = h[static_cast<std::size_t>(i)];
        double a = -hi_, b = hi_;
        if (x[i] - hi_ < 0.0) a = 2.0 * hi_;  // near the lower face: +h and +2h
        if (x[i] + hi_ > 1.0) b = -2.0 * hi_;  // near the upper face: -h and -2h
        if (a > 0.0 && b < 0.0) a = -x[i], b = 1.0 - x[i];  // h above half the cube: both faces
        lo[i] = std::min(a, b);
        hi[i] = std::max(a, b);
        Eigen::VectorXd p = x;
        p[i] = std::clamp(x[i] + lo[i], 0.0, 1.0);
        points.push_back(p);
        p[i] = std::clamp(x[i] + hi[i], 0.0, 1.0);
        points.push_back(p);
      }
      const long n_stencil = fit(static_cast<long>(points.size()));
      if (n_stencil <= 0) {
        reason = StopReason::MaxEvaluations;
        break;
      }
      points.resize(static_cast<std::size_t>(n_stencil));
      const long generation = result.generations + 1;
      evaluate(generation);
      // The best point of the stencil, and the model step from the block's coordinates.
      std::size_t best_k = 0;
      for (std::size_t k = 1; k < costs.size(); ++k)
        if (costs[k] < costs[best_k]) best_k = k;
      Eigen::VectorXd best_x = points[best_k];
      double best_f = costs[best_k];
      // A stencil cut short by the budget ends the run: no model step, no scale changes.
      const bool whole = n_stencil == 2L * (c1 - c0);
      // Which of the block's coordinates failed: both stencil points no better than the centre.
      failed.assign(whole ? static_cast<std::size_t>(c1 - c0) : 0, false);
      if (whole) {
        for (std::size_t k = 0; k < failed.size(); ++k) failed[k] = !(costs[2 * k] < f) && !(costs[2 * k + 1] < f);
        // The model step, coordinate by coordinate; a coordinate with an infinite cost on its
        // stencil (a diverged run) moves to its better finite point, if that beats f.
        step.setZero();
        for (int j = c0; j < c1; ++j) {
          const int i = order[j];
          const std::size_t k = static_cast<std::size_t>(2 * (j - c0));
          const double fa = costs[k], fb = costs[k + 1];
          double s = 0.0;
          if (std::isfinite(fa) && std::isfinite(fb) && std::isfinite(f)) {
            double g = 0.0, c = 0.0;
            parabola(lo[i], fa, f, hi[i], fb, g, c);
            // Newton's step within 2h: the stencil's model is trusted about as far as it reaches
            // (a flat or concave coordinate steps 2h along its slope).
            s = -g / std::max(c, std::abs(g) / (2.0 * h[static_cast<std::size_t>(i)]));
            if (!std::isfinite(s)) s = 0.0;
          } else if (std::isfinite(fa) && fa < f && !(fb < fa)) {
            s = lo[i];
          } else if (std::isfinite(fb) && fb < f) {
            s = hi[i];
          }
          step[i] = s;
        }
        const long n_line = fit(options_.line_points);
        if (n_line > 0 && step.cwiseAbs().maxCoeff() > 0.0) {
          points.clear();
          double t = 1.0;
          for (long k = 0; k < n_line; ++k, t *= 0.5)
            points.push_back((x + t * step).cwiseMax(0.0).cwiseMin(1.0));
          // Pattern moves (Hooke & Jeeves): the step plus 1, 2 and 4 times the last move, so
          // that a run of moves the same way, down a valley the coordinates do not align with,
          // speeds up instead of being rebuilt from 2h steps each time.
          if (have_prev) {
            const Eigen::VectorXd m = x - x_prev;
            for (double k : {1.0, 2.0, 4.0})
              if (budget <= 0 || result.evaluations + static_cast<long>(points.size()) < budget)
                points.push_back((x + step + k * m).cwiseMax(0.0).cwiseMin(1.0));
          }
          evaluate(generation);
          for (std::size_t k = 0; k < costs.size(); ++k)
            if (costs[k] < best_f) best_f = costs[k], best_x = points[k];
        }
      }
      result.generations = generation;
      if (best_f < f) {
        x_prev = x;
        have_prev = true;
        x = best_x;
        f = best_f;
      }
      for (std::size_t k = 0; k < failed.size(); ++k)
        if (failed[k]) h[static_cast<std::size_t>(order[static_cast<std::size_t>(c0) + k])] *= 0.5;
    }
  } catch (...) {
    fail_with_current_exception(result, stage);
    reason = StopReason::Failed;
  }
  result.reason = *reason;
  result.elapsed_s = monitor.elapsed_s();
  return result;
}

}  // namespace quadtune
