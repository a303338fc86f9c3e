// The hypervolume ratios of NSGA-II on the test problems at 1,000, 5,000 and 20,000
// evaluations, median of 5 seeds: a measurement, not a check, so it is disabled. Run it with
//   nsga2_benchmark_test --gtest_also_run_disabled_tests
// The ratio is the hypervolume of the run's front (the archive after the last generation
// within the budget) over that of 10,000 points of the true front, both against (1.1, ..., 1.1).
#include <algorithm>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "tuner/benchmark/mo_test_functions.hpp"
#include "tuner/pareto/hypervolume.hpp"
#include "tuner/pareto/nsga2.hpp"

namespace quadtune {
namespace {

TEST(Nsga2Benchmark, DISABLED_HypervolumeRatios) {
  const std::vector<long> budgets{1000, 5000, 20000};
  std::printf("%-7s %-10s %8s %8s %8s   (median of 5 seeds; min..max at 20,000)\n", "problem", "population",
              "1000", "5000", "20000");
  for (const std::string name : {"zdt1", "zdt2", "zdt3", "dtlz2"}) {
    const MoTestProblem p = make_mo_test_problem(name);
    const std::vector<double> ref(static_cast<std::size_t>(p.objectives), 1.1);
    const double truth = hypervolume(p.sample_front(10000), ref);
    for (int population : {0, 40, 100}) {
      std::vector<std::vector<double>> ratios(budgets.size());
      for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        Nsga2Options o;
        o.population = population;
        Nsga2 nsga(o, seed);
        StopCriteria stop;
        stop.max_evaluations = budgets.back();
        const ParetoResult r = nsga.minimize(p.objective(), p.dim, p.objectives, std::nullopt, ref, stop, {});
        for (std::size_t b = 0; b < budgets.size(); ++b) {
          double hv = 0.0;
          for (const ParetoRecord& rec : r.history)
            if (rec.evaluations <= budgets[b]) hv = rec.hypervolume;
          ratios[b].push_back(hv / truth);
        }
      }
      Nsga2Options shown;
      shown.population = population;
      std::printf("%-7s %-10d", name.c_str(), nsga2_population(shown, p.dim));
      for (auto& v : ratios) {
        std::sort(v.begin(), v.end());
        std::printf(" %8.4f", v[2]);
      }
      std::printf("   %.4f..%.4f\n", ratios.back().front(), ratios.back().back());
    }
  }
}

}  // namespace
}  // namespace quadtune
