#include "tuner/benchmark/optimizer_suite.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace quadtune {

namespace {

constexpr double kInfinite = std::numeric_limits<double>::infinity();

GapSummary summarise(std::vector<double> gaps) {
  return {quantile(gaps, 0.5), quantile(gaps, 0.25), quantile(gaps, 0.75)};
}

}  // namespace

std::vector<SuiteBlock> paper_suite_plan() {
  const std::vector<std::string>& all = tuning_problem_names();
  return {{all, 300, 5}, {all, 1500, 5}, {{"pc-p2p", "sc-p2p", "pc-helix", "sc-helix"}, 6000, 3}};
}

std::vector<std::string> suite_algorithms() {
  return {"auto",     "csa",       "cmaes",     "GN_DIRECT_L", "GN_CRS2_LM",
          "GN_MLSL_LDS", "LN_SBPLX", "LN_BOBYQA", "LN_COBYLA",   "LN_NELDERMEAD"};
}

const OptimizerBenchmarkResult* SuiteResult::block(const std::string& problem, long budget) const {
  for (const auto& b : blocks)
    if (b.options.problem == problem && b.options.budget == budget) return &b;
  return nullptr;
}

std::optional<GapSummary> SuiteResult::gap(const std::string& problem, long budget,
                                           const std::string& algorithm) const {
  const OptimizerBenchmarkResult* b = block(problem, budget);
  if (!b) return std::nullopt;
  const double f = f_star.at(problem);
  std::vector<double> gaps;
  for (const BenchmarkRun& r : b->runs)
    if (r.algorithm == algorithm) gaps.push_back(r.best - f);
  if (gaps.empty()) return std::nullopt;
  return summarise(std::move(gaps));
}

std::optional<double> SuiteResult::equal_time(const std::string& problem, long budget) const {
  const OptimizerBenchmarkResult* b = block(problem, budget);
  if (!b || b->summaries.empty()) return std::nullopt;
  double t = kInfinite;
  for (const AlgorithmSummary& s : b->summaries) t = std::min(t, s.median_wall_s);
  return t;
}

std::optional<GapSummary> SuiteResult::gap_at_equal_time(const std::string& problem, long budget,
                                                         const std::string& algorithm) const {
  const OptimizerBenchmarkResult* b = block(problem, budget);
  const auto t = equal_time(problem, budget);
  if (!b || !t) return std::nullopt;
  const double f = f_star.at(problem);
  std::vector<double> gaps;
  for (const BenchmarkRun& r : b->runs)
    if (r.algorithm == algorithm) gaps.push_back(best_at_time(r, *t) - f);
  if (gaps.empty()) return std::nullopt;
  return summarise(std::move(gaps));
}

std::vector<std::string> SuiteResult::problems_at(long budget) const {
  std::vector<std::string> out;
  for (const auto& b : blocks)
    if (b.options.budget == budget) out.push_back(b.options.problem);
  return out;
}

double SuiteResult::median_gap(long budget, const std::string& algorithm, bool at_equal_time) const {
  std::vector<double> medians;
  for (const std::string& p : problems_at(budget)) {
    const auto g = at_equal_time ? gap_at_equal_time(p, budget, algorithm) : gap(p, budget, algorithm);
    if (g) medians.push_back(g->median);
  }
  return quantile(std::move(medians), 0.5);
}

std::vector<EcdfPoint> SuiteResult::ecdf(long budget, const std::string& algorithm) const {
  static const double kTolerances[] = {1e-1, 1e-2, 1e-3, 1e-4};
  std::vector<long> hits;
  long triples = 0;
  for (const auto& b : blocks) {
    if (b.options.budget != budget) continue;
    const double f = f_star.at(b.options.problem);
    for (const BenchmarkRun& r : b.runs) {
      if (r.algorithm != algorithm) continue;
      for (double tol : kTolerances) {
        ++triples;
        if (auto e = evaluations_to_reach(r, f + tol * std::abs(f))) hits.push_back(*e);
      }
    }
  }
  return ecdf_of(std::move(hits), triples, budget);
}

SuiteResult combine_suite(std::vector<OptimizerBenchmarkResult> blocks) {
  SuiteResult s;
  if (blocks.empty()) return s;
  s.algorithms = blocks.front().options.algorithms;
  for (const auto& b : blocks) {
    if (b.options.algorithms != s.algorithms)
      throw std::invalid_argument("combine_suite: the blocks were run with different algorithms");
    if (std::find(s.budgets.begin(), s.budgets.end(), b.options.budget) == s.budgets.end())
      s.budgets.push_back(b.options.budget);
    auto [it, fresh] = s.f_star.emplace(b.options.problem, b.f_best);
    if (!fresh) it->second = std::min(it->second, b.f_best);
  }
  std::sort(s.budgets.begin(), s.budgets.end());
  s.blocks = std::move(blocks);
  return s;
}

}  // namespace quadtune
