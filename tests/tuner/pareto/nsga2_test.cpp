#include "tuner/pareto/nsga2.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "core/schema.hpp"
#include "tuner/benchmark/mo_test_functions.hpp"
#include "tuner/pareto/hypervolume.hpp"

namespace quadtune {
namespace {

using Batch = std::vector<Eigen::VectorXd>;

/// Keeps every batch asked and the scores given back.
struct ScoreRecorder {
  std::function<PointScore(const Eigen::VectorXd&)> f;
  std::vector<Batch> batches;
  std::vector<std::vector<PointScore>> scores;
  bool outside = false;

  ScoreObjective objective() {
    return [this](const Batch& points, std::vector<PointScore>& s) {
      batches.push_back(points);
      for (std::size_t i = 0; i < points.size(); ++i) {
        outside = outside || (points[i].array() < 0.0).any() || (points[i].array() > 1.0).any();
        s[i] = f(points[i]);
      }
      scores.push_back(s);
    };
  }
};

StopCriteria evals(long n) {
  StopCriteria s;
  s.max_evaluations = n;
  return s;
}

std::vector<std::vector<double>> objectives_of(const std::vector<FrontPoint>& front) {
  std::vector<std::vector<double>> out;
  for (const FrontPoint& p : front) out.push_back(p.score.objectives);
  return out;
}

ParetoResult run(const MoTestProblem& p, std::uint64_t seed, long budget, int population = 0,
                 std::optional<std::vector<double>> ref = std::nullopt) {
  Nsga2Options o;
  o.population = population;
  Nsga2 nsga(o, seed);
  return nsga.minimize(p.objective(), p.dim, p.objectives, std::nullopt, ref, evals(budget), {});
}

double hv_ratio(const MoTestProblem& p, const ParetoResult& r, const std::vector<double>& ref) {
  return hypervolume(objectives_of(r.front), ref) / hypervolume(p.sample_front(10000), ref);
}

/// The median over seeds 1 to 5 of hv_ratio for runs with `o` at `budget` evaluations: how a
/// variation is held to what its 25-seed measurement found.
double median_hv_ratio_of_seeds_1_to_5(const MoTestProblem& p, const Nsga2Options& o, long budget,
                                       const std::vector<double>& ref) {
  std::vector<double> ratios;
  for (std::uint64_t seed = 1; seed <= 5; ++seed)
    ratios.push_back(hv_ratio(
        p, Nsga2(o, seed).minimize(p.objective(), p.dim, p.objectives, std::nullopt, ref, evals(budget), {}), ref));
  std::sort(ratios.begin(), ratios.end());
  return ratios[2];
}

void expect_same_front(const ParetoResult& a, const ParetoResult& b) {
  ASSERT_EQ(a.front.size(), b.front.size());
  for (std::size_t i = 0; i < a.front.size(); ++i) {
    EXPECT_EQ(a.front[i].unit, b.front[i].unit);
    EXPECT_EQ(a.front[i].score.objectives, b.front[i].score.objectives);
    EXPECT_EQ(a.front[i].evaluation, b.front[i].evaluation);
  }
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t i = 0; i < a.history.size(); ++i) {
    EXPECT_EQ(a.history[i].hypervolume, b.history[i].hypervolume);
    EXPECT_EQ(a.history[i].front_size, b.history[i].front_size);
    EXPECT_EQ(a.history[i].evaluations, b.history[i].evaluations);
  }
  EXPECT_EQ(a.reference, b.reference);
  EXPECT_EQ(a.reason, b.reason);
}

// --- options ------------------------------------------------------------------------------

TEST(Nsga2Options, DefaultsAreValid) {
  EXPECT_FALSE(Nsga2Options{}.validate());
  EXPECT_NO_THROW(Nsga2({}, 1));
}

TEST(Nsga2Options, ValidateNamesKeyValueAndExpectation) {
  Nsga2Options o;
  o.population = 10;
  EXPECT_EQ(o.validate().value_or(""),
            "optimizer.population = 10: not a multiple of 4 (the tournaments take the population four at a time): "
            "use 4 ceil(population / 4), or 0 for the default");
  o.population = 4;
  EXPECT_EQ(o.validate().value_or(""), "optimizer.population = 4: below the smallest population, 8 (or 0 for the default)");
  o.population = -4;
  EXPECT_EQ(o.validate().value_or(""),
            "optimizer.population = -4: must be at least 0 (0 = 4 ceil((10 + 2 n) / 4), at most 4 floor(max_evaluations "
            "/ 100) and at least 8; else a multiple of 4, at least 8)");
  o = {};
  o.crossover_probability = 1.5;
  EXPECT_EQ(o.validate().value_or(""), "optimizer.crossover_probability = 1.5: must be in [0, 1]");
  o = {};
  o.crossover_eta = -1;
  EXPECT_EQ(o.validate().value_or(""), "optimizer.crossover_eta = -1: must be finite and >= 0");
  o = {};
  o.swap_probability = -0.1;
  EXPECT_EQ(o.validate().value_or(""), "optimizer.swap_probability = -0.1: must be in [0, 1] (0 = SBX alone)");
  o = {};
  o.offspring = 7;
  EXPECT_EQ(o.validate().value_or(""),
            "optimizer.offspring = 7: not a multiple of 2 (the children come in pairs): use offspring + 1, or 0 for "
            "the population");
  o.population = 16;
  o.offspring = 20;
  EXPECT_EQ(o.validate().value_or(""),
            "optimizer.offspring = 20: more than the population of 16 (two tournaments per individual at most): use "
            "at most the population, or 0");
  o = {};
  o.mutation_probability = 2;
  EXPECT_EQ(o.validate().value_or(""), "optimizer.mutation_probability = 2: must be in [0, 1] (0 = 1/n)");
  o = {};
  o.mutation_eta = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(o.validate().value_or(""), "optimizer.mutation_eta = nan: must be finite and >= 0");
  EXPECT_THROW(Nsga2(o, 1), std::invalid_argument);
}

TEST(Nsga2Options, SchemaHasTheOptimizerKeys) {
  std::vector<std::string> keys;
  for (const auto& f : nsga2_options_schema().fields) keys.emplace_back(f.key);
  EXPECT_EQ(nsga2_options_schema().section, "optimizer");
  EXPECT_EQ(keys, (std::vector<std::string>{"population", "crossover_probability", "crossover_eta",
                                            "swap_probability", "mutation_probability", "mutation_eta",
                                            "offspring", "survival"}));
}

TEST(Nsga2Options, SurvivalIsHypervolumeByDefaultOrCrowdingByName) {
  EXPECT_EQ(Nsga2Options{}.survival, Nsga2Survival::Hypervolume);
  EXPECT_EQ(nsga2_survival_table().parse("hypervolume"), Nsga2Survival::Hypervolume);
  EXPECT_EQ(nsga2_survival_table().parse("Crowding"), Nsga2Survival::Crowding);
  EXPECT_EQ(nsga2_survival_table().parse("sms"), std::nullopt);
}

TEST(Nsga2Options, DefaultPopulationGrowsWithTheDimensionInFours) {
  EXPECT_EQ(nsga2_default_population(1), 12);
  EXPECT_EQ(nsga2_default_population(2), 16);
  EXPECT_EQ(nsga2_default_population(15), 40);
  EXPECT_EQ(nsga2_default_population(30), 72);
  for (int d = 1; d < 60; ++d) {
    EXPECT_EQ(nsga2_default_population(d) % 4, 0);
    EXPECT_GE(nsga2_default_population(d), 10 + 2 * d);
  }
  Nsga2Options o;
  o.population = 24;
  EXPECT_EQ(nsga2_population(o, 30), 24);
  EXPECT_EQ(nsga2_population(o, 30, 100), 24) << "a population given is kept at any budget";
}

TEST(Nsga2Options, DefaultPopulationLeavesRoomFor25GenerationsOfTheBudget) {
  // At most 4 floor(B / 100), so B / N >= 25: ZDT's 72 is 40 at 1,000 evaluations, SC's 60 too.
  EXPECT_EQ(nsga2_default_population(30, 1000), 40);
  EXPECT_EQ(nsga2_default_population(24, 1000), 40);
  EXPECT_EQ(nsga2_default_population(24, 1099), 40);
  EXPECT_EQ(nsga2_default_population(24, 1100), 44);
  // A budget that leaves the dimension's population 25 generations does not change it.
  EXPECT_EQ(nsga2_default_population(30, 1800), 72);
  EXPECT_EQ(nsga2_default_population(30, 20000), 72);
  EXPECT_EQ(nsga2_default_population(15, 1000), 40);
  EXPECT_EQ(nsga2_default_population(30, 0), 72) << "0: no evaluation budget (a clock or a generation count)";
  // Never below the smallest population, so any budget from 8 affords the initial population.
  EXPECT_EQ(nsga2_default_population(30, 150), kNsga2MinPopulation);
  EXPECT_EQ(nsga2_default_population(30, 8), kNsga2MinPopulation);
  for (long b = 8; b < 3000; b += 7) {
    const int n = nsga2_default_population(30, b);
    EXPECT_EQ(n % 4, 0) << b;
    EXPECT_LE(n, b) << b;
    EXPECT_TRUE(n == kNsga2MinPopulation || b / n >= kNsga2MinGenerations) << b;
  }
}

// --- sorting and crowding -----------------------------------------------------------------

TEST(NondominatedFronts, RanksUnderConstrainedDomination) {
  const std::vector<PointScore> s{{{1, 4}, 0}, {{2, 2}, 0}, {{3, 3}, 0}, {{0, 0}, 1.0},
                                  {{4, 1}, 0}, {{5, 5}, 0}, {{0, 0}, 0.5}};
  const auto fronts = nondominated_fronts(s);
  ASSERT_EQ(fronts.size(), 5u);
  EXPECT_EQ(fronts[0], (std::vector<std::size_t>{0, 1, 4}));
  EXPECT_EQ(fronts[1], (std::vector<std::size_t>{2}));
  EXPECT_EQ(fronts[2], (std::vector<std::size_t>{5}));
  EXPECT_EQ(fronts[3], (std::vector<std::size_t>{6}));  // infeasible: by violation
  EXPECT_EQ(fronts[4], (std::vector<std::size_t>{3}));
}

TEST(CrowdingDistance, EndsAreInfiniteAndInteriorSumsNormalisedGaps) {
  const std::vector<PointScore> s{{{0, 4}, 0}, {{1, 2}, 0}, {{3, 1}, 0}, {{4, 0}, 0}, {{9, 9}, 0}};
  const std::vector<std::size_t> front{0, 1, 2, 3};
  const std::vector<double> d = crowding_distances(s, front);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(d[0], inf);
  EXPECT_EQ(d[3], inf);
  EXPECT_DOUBLE_EQ(d[1], (3.0 - 0.0) / 4.0 + (4.0 - 1.0) / 4.0);
  EXPECT_DOUBLE_EQ(d[2], (4.0 - 1.0) / 4.0 + (2.0 - 0.0) / 4.0);
  EXPECT_EQ(crowding_distances(s, std::vector<std::size_t>{0, 4}), (std::vector<double>{inf, inf}));
}

// --- survival by hypervolume ---------------------------------------------------------------

TEST(HypervolumeSurvivors, TwoObjectivesDropTheSmallestRectangleAgainAndAgainAndKeepTheEnds) {
  // Sorted by f1 the interior rectangles to the neighbours are (1.5 - 1)(4 - 2) = 1,
  // (3 - 1.5)(2 - 1.8) = 0.3 and (4 - 3)(1.8 - 1) = 0.8: (1.5, 1.8) goes first. Then (1, 2)
  // has (3 - 1)(4 - 2) = 4 and (3, 1) has (4 - 3)(2 - 1) = 1: (3, 1) goes. The ends stay.
  const std::vector<PointScore> s{{{3, 1}, 0}, {{0, 4}, 0}, {{1.5, 1.8}, 0}, {{4, 0}, 0}, {{1, 2}, 0}};
  const std::vector<std::size_t> front{0, 1, 2, 3, 4};
  EXPECT_EQ(hypervolume_survivors(s, front, 5), (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(hypervolume_survivors(s, front, 4), (std::vector<std::size_t>{0, 1, 3, 4}));
  EXPECT_EQ(hypervolume_survivors(s, front, 3), (std::vector<std::size_t>{1, 3, 4}));
  EXPECT_EQ(hypervolume_survivors(s, front, 2), (std::vector<std::size_t>{1, 3}));
  // Only the ends left and still too many: the later in front order goes.
  EXPECT_EQ(hypervolume_survivors(s, front, 1), (std::vector<std::size_t>{1}));
}

TEST(HypervolumeSurvivors, ADuplicateAddsNothingAndTheLaterCopyGoesFirst) {
  const std::vector<PointScore> s{{{0, 4}, 0}, {{2, 2}, 0}, {{4, 0}, 0}, {{2, 2}, 0}, {{1, 3}, 0}};
  const std::vector<std::size_t> front{0, 1, 2, 3, 4};
  EXPECT_EQ(hypervolume_survivors(s, front, 4), (std::vector<std::size_t>{0, 1, 2, 4}));
  // Nor does a duplicate of an end.
  const std::vector<PointScore> e{{{0, 4}, 0}, {{2, 2}, 0}, {{4, 0}, 0}, {{4, 0}, 0}};
  EXPECT_EQ(hypervolume_survivors(e, std::vector<std::size_t>{0, 1, 2, 3}, 3), (std::vector<std::size_t>{0, 1, 2}));
}

TEST(HypervolumeSurvivors, ThreeObjectivesKeepTheCornersAndDropTheLeastExclusiveContributor) {
  // Points on the plane f1 + f2 + f3 = 1, reference r_k = max_k + range_k / 10 = 1.1. Each
  // corner is an objective's minimum once the tie (two corners have f1 = 0) is broken by the
  // next objective: (0, 0, 1) for f1, (1, 0, 0) for f2, (0, 1, 0) for f3. The rule for the rest,
  // written out the slow way: remove the one whose removal loses the least hypervolume (the
  // later on ties).
  const std::vector<PointScore> s{{{1, 0, 0}, 0},       {{0, 1, 0}, 0},       {{0, 0, 1}, 0},
                                  {{0.4, 0.3, 0.3}, 0}, {{0.5, 0.4, 0.1}, 0}, {{0.34, 0.33, 0.33}, 0},
                                  {{0.1, 0.1, 0.8}, 0}};
  const std::vector<std::size_t> front{0, 1, 2, 3, 4, 5, 6};
  const std::vector<double> r{1.1, 1.1, 1.1};
  const auto hv_of = [&](const std::vector<std::size_t>& members) {
    std::vector<std::vector<double>> pts;
    for (std::size_t i : members) pts.push_back(s[i].objectives);
    return hypervolume(pts, r);
  };
  std::vector<std::size_t> live = front;
  for (std::size_t keep = front.size() - 1; keep >= 3; --keep) {
    std::size_t out = 0;
    double least = std::numeric_limits<double>::infinity();
    for (std::size_t i = 3; i < live.size(); ++i) {  // live keeps the corners first
      std::vector<std::size_t> rest = live;
      rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(i));
      const double c = hv_of(live) - hv_of(rest);
      EXPECT_GT(c, 0.0);
      if (c <= least) least = c, out = i;
    }
    live.erase(live.begin() + static_cast<std::ptrdiff_t>(out));
    EXPECT_EQ(hypervolume_survivors(s, front, keep), live) << "keep " << keep;
  }
  EXPECT_EQ(hypervolume_survivors(s, front, 3), (std::vector<std::size_t>{0, 1, 2}));
  // Of the two close interior points, (0.4, 0.3, 0.3) adds less beside (0.34, 0.33, 0.33) than
  // the other way round: it goes first.
  EXPECT_EQ(hypervolume_survivors(s, front, 6), (std::vector<std::size_t>{0, 1, 2, 4, 5, 6}));
  // Fewer places than corners: the later corners go.
  EXPECT_EQ(hypervolume_survivors(s, front, 2), (std::vector<std::size_t>{0, 1}));
}

TEST(Nsga2, HypervolumeSurvivalIsDeterministicAndSpreadsTheDtlz2FrontFurther) {
  // The hypervolume survival keeps the points that add most to the measure the benchmark
  // scores (bench/results/pareto/seeds-25: better than crowding on DTLZ2 at every budget).
  // Seeds 1 to 3 at 5,000 evaluations, against the same reference point.
  const MoTestProblem p = dtlz2();
  const std::vector<double> ref{1.1, 1.1, 1.1};
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    Nsga2Options o;
    o.survival = Nsga2Survival::Hypervolume;
    const ParetoResult a = Nsga2(o, seed).minimize(p.objective(), p.dim, p.objectives, std::nullopt, ref, evals(5000), {});
    const ParetoResult b = Nsga2(o, seed).minimize(p.objective(), p.dim, p.objectives, std::nullopt, ref, evals(5000), {});
    expect_same_front(a, b);
    Nsga2Options c;
    c.survival = Nsga2Survival::Crowding;
    const ParetoResult crowding =
        Nsga2(c, seed).minimize(p.objective(), p.dim, p.objectives, std::nullopt, ref, evals(5000), {});
    EXPECT_GT(hv_ratio(p, a, ref), hv_ratio(p, crowding, ref)) << "seed " << seed;
  }
}

TEST(Nsga2, ExchangingTheCoordinatesSbxLeavesAloneReachesFurtherOnZdt1) {
  // swap_probability = 1/2 exchanges each coordinate SBX does not cross between the two
  // children; Deb's SBX alone (0, the default) keeps it with its parent. On ZDT1 the optimum
  // lies on the bounds x_2..x_30 = 0, where SBX's bounded spread cannot take a child past the
  // nearer parent, and the exchange copies it. Seeds 1 to 5 at 5,000 evaluations (25 seeds:
  // A = 0.92, docs/pareto.md#nsga-ii).
  const MoTestProblem p = zdt1();
  const std::vector<double> ref{1.1, 1.1 * 10.0};
  Nsga2Options exchange;
  exchange.swap_probability = 0.5;
  EXPECT_GT(median_hv_ratio_of_seeds_1_to_5(p, exchange, 5000, ref), median_hv_ratio_of_seeds_1_to_5(p, {}, 5000, ref));
}

// --- the run ------------------------------------------------------------------------------

TEST(Nsga2, SameSeedSameFrontOtherSeedAnother) {
  const MoTestProblem p = zdt1();
  const ParetoResult a = run(p, 5, 2000);
  const ParetoResult b = run(p, 5, 2000);
  expect_same_front(a, b);
  const ParetoResult c = run(p, 6, 2000);
  EXPECT_NE(a.history.back().hypervolume, c.history.back().hypervolume);
  EXPECT_FALSE(a.front.size() == c.front.size() && a.front.front().unit == c.front.front().unit);
}

TEST(Nsga2, EveryBatchIsThePopulationAndX0IsEvaluationOne) {
  ScoreRecorder r{zdt1(8).evaluate, {}, {}};
  Nsga2Options o;
  o.population = 16;
  Nsga2 nsga(o, 3);
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(8);  // on the front: (0, 1)
  const ParetoResult res = nsga.minimize(r.objective(), 8, 2, x0, std::nullopt, evals(16 * 10), {});
  ASSERT_EQ(r.batches.size(), 10u);
  for (const Batch& b : r.batches) EXPECT_EQ(b.size(), 16u);
  EXPECT_EQ(r.batches[0][0], x0);
  EXPECT_FALSE(r.outside);
  EXPECT_EQ(res.evaluations, 160);
  EXPECT_EQ(res.generations, 9);
  EXPECT_EQ(res.reason, StopReason::MaxEvaluations);
  // x0 scores (0, 1), which nothing can dominate: the front's first point, evaluation 1.
  ASSERT_FALSE(res.front.empty());
  EXPECT_EQ(res.front.front().evaluation, 1);
  EXPECT_EQ(res.front.front().unit, x0);
  // Without x0 nobody is at the corner.
  ScoreRecorder r2{zdt1(8).evaluate, {}, {}};
  (void)nsga.minimize(r2.objective(), 8, 2, std::nullopt, std::nullopt, evals(16), {});
  EXPECT_NE(r2.batches[0][0], x0);
}

TEST(Nsga2, OffspringIsTheBatchOfEveryGenerationAfterTheFirst) {
  // offspring = lambda < N: the initial population, then generations of lambda children, each
  // one batch, as many as the budget holds whole.
  ScoreRecorder r{zdt1(8).evaluate, {}, {}};
  Nsga2Options o;
  o.population = 16;
  o.offspring = 6;
  const ParetoResult res =
      Nsga2(o, 3).minimize(r.objective(), 8, 2, std::nullopt, std::nullopt, evals(16 + 6 * 9 + 5), {});
  ASSERT_EQ(r.batches.size(), 10u);
  EXPECT_EQ(r.batches[0].size(), 16u);
  for (std::size_t b = 1; b < r.batches.size(); ++b) EXPECT_EQ(r.batches[b].size(), 6u);
  EXPECT_EQ(res.evaluations, 16 + 6 * 9);
  EXPECT_EQ(res.generations, 9);
  EXPECT_EQ(res.reason, StopReason::MaxEvaluations);
  // offspring = N is Deb's generation, the default: the same run.
  o.offspring = 16;
  expect_same_front(Nsga2(o, 3).minimize(zdt1(8).objective(), 8, 2, std::nullopt, std::nullopt, evals(160), {}),
                    Nsga2(Nsga2Options{.population = 16}, 3)
                        .minimize(zdt1(8).objective(), 8, 2, std::nullopt, std::nullopt, evals(160), {}));
  // More than the population (here the default's 16 for 2 variables) is refused when the run starts.
  Nsga2Options big;
  big.offspring = 18;
  const MoTestProblem p2 = zdt1(2);
  EXPECT_THROW((void)Nsga2(big, 1).minimize(p2.objective(), 2, 2, std::nullopt, std::nullopt, evals(100), {}),
               std::invalid_argument);
}

TEST(Nsga2, HalfThePopulationPerGenerationReachesFurtherOnZdt3) {
  // offspring = N / 2 sorts the population again after half as many evaluations: on ZDT3 at
  // 5,000 evaluations the median of seeds 1 to 5 is higher (25 seeds: A = 0.89,
  // docs/pareto.md#nsga-ii; on the controller problems it is not better, hence not the default).
  const MoTestProblem p = zdt3();
  const std::vector<double> ref{1.1, 1.1 * 10.0};
  Nsga2Options half;
  half.offspring = nsga2_default_population(p.dim, 5000) / 2;
  EXPECT_GT(median_hv_ratio_of_seeds_1_to_5(p, half, 5000, ref), median_hv_ratio_of_seeds_1_to_5(p, {}, 5000, ref));
}

TEST(Nsga2, NeverExceedsTheBudgetAndHonoursEveryStopRule) {
  const MoTestProblem p = zdt2();
  for (long budget : {72L, 100L, 143L, 144L, 1000L}) {
    ScoreRecorder r{p.evaluate, {}, {}};
    Nsga2 nsga({}, 1);  // population 72 for 30 variables
    const ParetoResult res = nsga.minimize(r.objective(), p.dim, 2, std::nullopt, std::nullopt, evals(budget), {});
    long asked = 0;
    for (const Batch& b : r.batches) asked += static_cast<long>(b.size());
    EXPECT_EQ(asked, res.evaluations);
    EXPECT_LE(res.evaluations, budget);
    EXPECT_GT(res.evaluations + 72, budget);
    EXPECT_EQ(res.reason, StopReason::MaxEvaluations);
    EXPECT_EQ(res.history.size(), static_cast<std::size_t>(res.generations + 1));
  }
  StopCriteria gens;
  gens.max_generations = 3;
  Nsga2 nsga({}, 1);
  ParetoResult res = nsga.minimize(p.objective(), p.dim, 2, std::nullopt, std::nullopt, gens, {});
  EXPECT_EQ(res.reason, StopReason::MaxGenerations);
  EXPECT_EQ(res.generations, 3);
  EXPECT_EQ(res.evaluations, 4 * 72);

  int polls = 0;
  ParetoHooks hooks;
  hooks.should_stop = [&] { return ++polls == 2; };
  res = nsga.minimize(p.objective(), p.dim, 2, std::nullopt, std::nullopt, evals(100000), hooks);
  EXPECT_EQ(res.reason, StopReason::Interrupted);
  EXPECT_EQ(res.evaluations, 2 * 72);

  StopCriteria wall;
  wall.wall_seconds = 1e-9;
  res = nsga.minimize(p.objective(), p.dim, 2, std::nullopt, std::nullopt, wall, {});
  EXPECT_EQ(res.reason, StopReason::WallClock);
  EXPECT_EQ(res.evaluations, 72);
}

TEST(Nsga2, RecordsEveryGenerationAndTheHookSeesTheFront) {
  const MoTestProblem p = zdt1();
  std::vector<ParetoRecord> seen;
  ParetoHooks hooks;
  hooks.on_generation = [&](const ParetoRecord& rec, const ParetoResult& so_far) {
    seen.push_back(rec);
    EXPECT_EQ(static_cast<long>(so_far.front.size()), rec.front_size);
    EXPECT_EQ(so_far.history.size(), seen.size());
    EXPECT_EQ(so_far.evaluations, rec.evaluations);
  };
  Nsga2Options o;
  o.population = 40;
  Nsga2 nsga(o, 9);
  const std::vector<double> ref{1.1, 10.0};
  const ParetoResult res = nsga.minimize(p.objective(), p.dim, 2, std::nullopt, ref, evals(40 * 25), hooks);
  ASSERT_EQ(seen.size(), 25u);
  EXPECT_EQ(res.reference, ref);
  for (std::size_t g = 0; g < seen.size(); ++g) {
    EXPECT_EQ(seen[g].generation, static_cast<long>(g));
    EXPECT_EQ(seen[g].evaluations, 40 * static_cast<long>(g + 1));
    EXPECT_EQ(seen[g].feasible, 40);
    if (g > 0) {
      EXPECT_GE(seen[g].hypervolume, seen[g - 1].hypervolume);  // the archive only improves
    }
  }
  EXPECT_GT(seen.back().hypervolume, seen.front().hypervolume);
  EXPECT_DOUBLE_EQ(seen.back().hypervolume, hypervolume(objectives_of(res.front), ref));
  // The front: sorted, mutually non-dominated, feasible.
  for (std::size_t i = 0; i + 1 < res.front.size(); ++i)
    EXPECT_LT(res.front[i].score.objectives[0], res.front[i + 1].score.objectives[0]);
  for (const FrontPoint& a : res.front)
    for (const FrontPoint& b : res.front) EXPECT_FALSE(constrained_dominates(a.score, b.score));
  EXPECT_FALSE(res.least_infeasible);
}

TEST(Nsga2, FixesTheDefaultReferenceFromTheInitialPopulation) {
  const MoTestProblem p = zdt1();
  ScoreRecorder r{p.evaluate, {}, {}};
  Nsga2 nsga({}, 4);
  const ParetoResult res = nsga.minimize(r.objective(), p.dim, 2, std::nullopt, std::nullopt, evals(720), {});
  EXPECT_EQ(res.reference, pareto_default_reference(r.scores[0]));
  // Every initial point counts: the first record's hypervolume is positive.
  EXPECT_GT(res.history.front().hypervolume, 0.0);
}

TEST(Nsga2, ReplayingTheScoresAsksTheSamePoints) {
  const MoTestProblem p = constr();
  ScoreRecorder live{p.evaluate, {}, {}};
  Nsga2 nsga({}, 77);
  const ParetoResult a = nsga.minimize(live.objective(), p.dim, 2, std::nullopt, std::nullopt, evals(800), {});
  std::size_t next = 0;
  bool same = true;
  const ScoreObjective replay = [&](const Batch& points, std::vector<PointScore>& s) {
    ASSERT_LT(next, live.batches.size());
    same = same && points == live.batches[next];  // Eigen's == is exact, bit for bit
    s = live.scores[next++];
  };
  Nsga2 again({}, 77);
  const ParetoResult b = again.minimize(replay, p.dim, 2, std::nullopt, std::nullopt, evals(800), {});
  EXPECT_TRUE(same);
  EXPECT_EQ(next, live.batches.size());
  expect_same_front(a, b);
}

TEST(Nsga2, ReachesTheZdt1Front) {
  // Deb et al.'s set-up: 100 individuals; 20,000 evaluations; HV against (1.1, 1.1).
  const MoTestProblem p = zdt1();
  const std::vector<double> ref{1.1, 1.1};
  const ParetoResult res = run(p, 1, 20000, 100, ref);
  EXPECT_EQ(res.evaluations, 20000);
  EXPECT_GE(hv_ratio(p, res, ref), 0.98);
}

TEST(Nsga2, ReachesTheZdt2Zdt3AndDtlz2Fronts) {
  // Bars below the smallest of 5 seeds at 20,000 evaluations with the default population
  // (nsga2_benchmark_test): zdt2 0.9949, zdt3 0.9988, dtlz2 0.9842.
  struct Case {
    MoTestProblem p;
    std::vector<double> ref;
    double bar;
  };
  const std::vector<Case> cases{{zdt2(), {1.1, 1.1}, 0.99}, {zdt3(), {1.1, 1.1}, 0.995}, {dtlz2(), {1.1, 1.1, 1.1}, 0.98}};
  for (const Case& c : cases) {
    const ParetoResult res = run(c.p, 2, 20000, 0, c.ref);
    EXPECT_GE(hv_ratio(c.p, res, c.ref), c.bar) << c.p.name;
  }
}

TEST(Nsga2, FindsTheConstrFrontFeasible) {
  const MoTestProblem p = constr();
  const std::vector<double> ref{1.1, 10.0};
  const ParetoResult res = run(p, 3, 5000, 0, ref);
  ASSERT_GE(res.front.size(), 50u);
  const auto truth = p.sample_front(20000);
  double worst = 0.0, sum = 0.0;
  for (const FrontPoint& f : res.front) {
    EXPECT_TRUE(f.score.feasible());
    EXPECT_LE(p.evaluate(f.unit).violation, 0.0);
    // Distance to the true front, the objectives scaled by its ranges (f1: 0.61, f2: 8).
    double d = std::numeric_limits<double>::infinity();
    for (const auto& t : truth)
      d = std::min(d, std::hypot((f.score.objectives[0] - t[0]) / 0.61, (f.score.objectives[1] - t[1]) / 8.0));
    worst = std::max(worst, d);
    sum += d;
  }
  // Measured: mean 0.0010, worst 0.014 (a point found early where the front is still sparse
  // stays in the archive until something dominates it), hypervolume ratio 0.9929.
  EXPECT_LT(sum / static_cast<double>(res.front.size()), 0.002);
  EXPECT_LT(worst, 0.02);
  EXPECT_GE(hv_ratio(p, res, ref), 0.99);
}

TEST(Nsga2, WithoutAFeasiblePointReportsTheLeastInfeasible) {
  const ScoreObjective never = [](const Batch& points, std::vector<PointScore>& s) {
    for (std::size_t i = 0; i < points.size(); ++i) s[i] = {{points[i][0], 1.0 - points[i][0]}, 1.0 + points[i][1]};
  };
  Nsga2Options o;
  o.population = 8;
  Nsga2 nsga(o, 2);
  const ParetoResult res = nsga.minimize(never, 2, 2, std::nullopt, std::vector<double>{2.0, 2.0}, evals(80), {});
  EXPECT_EQ(res.reason, StopReason::MaxEvaluations);
  EXPECT_TRUE(res.front.empty());
  ASSERT_TRUE(res.least_infeasible);
  EXPECT_LT(res.least_infeasible->score.violation, 1.05);  // selection pushes x2 towards 0
  for (const ParetoRecord& rec : res.history) {
    EXPECT_EQ(rec.hypervolume, 0.0);
    EXPECT_EQ(rec.feasible, 0);
  }
}

TEST(Nsga2, AThrowingObjectiveOrHookFailsTheRun) {
  const MoTestProblem p = zdt1(4);
  Nsga2Options o;
  o.population = 8;
  Nsga2 nsga(o, 1);
  int calls = 0;
  const ScoreObjective throws = [&](const Batch& points, std::vector<PointScore>& s) {
    if (++calls == 3) throw std::runtime_error("simulator crashed");
    p.objective()(points, s);
  };
  ParetoResult res = nsga.minimize(throws, p.dim, 2, std::nullopt, std::nullopt, evals(800), {});
  EXPECT_EQ(res.reason, StopReason::Failed);
  EXPECT_EQ(res.message, "the objective threw after 16 evaluations: simulator crashed");
  EXPECT_EQ(res.evaluations, 16);
  EXPECT_EQ(res.generations, 1);
  EXPECT_FALSE(res.front.empty());  // what was found before stays

  ParetoHooks hooks;
  hooks.on_generation = [](const ParetoRecord& rec, const ParetoResult&) {
    if (rec.generation == 1) throw std::runtime_error("disk full");
  };
  res = nsga.minimize(p.objective(), p.dim, 2, std::nullopt, std::nullopt, evals(800), hooks);
  EXPECT_EQ(res.reason, StopReason::Failed);
  EXPECT_EQ(res.message, "the on_generation hook threw after 16 evaluations: disk full");

  const ScoreObjective negative = [](const Batch& points, std::vector<PointScore>& s) {
    for (std::size_t i = 0; i < points.size(); ++i) s[i] = {{0.0, 0.0}, i == 5 ? -0.5 : 0.0};
  };
  res = nsga.minimize(negative, p.dim, 2, std::nullopt, std::nullopt, evals(800), {});
  EXPECT_EQ(res.reason, StopReason::Failed);
  EXPECT_EQ(res.message,
            "the objective threw after 0 evaluations: returned violation -0.5 for point 5 of the batch: must be >= 0 "
            "(0 = feasible)");

  const ScoreObjective short_scores = [](const Batch&, std::vector<PointScore>& s) { s.resize(3); };
  res = nsga.minimize(short_scores, p.dim, 2, std::nullopt, std::nullopt, evals(800), {});
  EXPECT_EQ(res.message, "the objective threw after 0 evaluations: returned 3 scores for 8 points");
}

TEST(Nsga2, RefusesBadSetUps) {
  const MoTestProblem p = zdt1();
  Nsga2 nsga({}, 1);
  const auto o = p.objective();
  EXPECT_THROW((void)nsga.minimize(o, p.dim, 1, std::nullopt, std::nullopt, evals(1000), {}), std::invalid_argument);
  EXPECT_THROW((void)nsga.minimize(o, p.dim, 2, std::nullopt, std::vector<double>{1.0}, evals(1000), {}),
               std::invalid_argument);
  EXPECT_THROW((void)nsga.minimize(o, p.dim, 2, std::nullopt,
                                   std::vector<double>{1.0, std::numeric_limits<double>::infinity()}, evals(1000), {}),
               std::invalid_argument);
  EXPECT_THROW((void)nsga.minimize(o, p.dim, 2, Eigen::VectorXd::Constant(p.dim, 1.5), std::nullopt, evals(1000), {}),
               std::invalid_argument);
  Nsga2Options of72;
  of72.population = 72;  // the default fits any budget from 8 (nsga2_default_population); a given one may not
  try {
    (void)Nsga2(of72, 1).minimize(o, p.dim, 2, std::nullopt, std::nullopt, evals(71), {});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "NSGA-II: stop.max_evaluations = 71 is less than the initial population of 72 points");
  }
  try {
    (void)nsga.minimize(o, p.dim, 2, std::nullopt, std::nullopt, evals(7), {});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "NSGA-II: stop.max_evaluations = 7 is less than the initial population of 8 points");
  }
  StopCriteria target = evals(1000);
  target.target_cost = 0.0;
  try {
    (void)nsga.minimize(o, p.dim, 2, std::nullopt, std::nullopt, target, {});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "NSGA-II: budget.target_cost is a single-objective rule: end a multi-objective run by "
                 "max_evaluations, max_generations or wall_seconds");
  }
}

}  // namespace
}  // namespace quadtune
