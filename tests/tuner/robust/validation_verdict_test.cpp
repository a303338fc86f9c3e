// The verdict of a validation against its base gains (tuner/robust/validation_verdict.hpp): worse on
// the median or on the failures gives the warning in words, any failure refuses the set, and
// a summary read back gives the same verdict.
#include "tuner/robust/validation_verdict.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "report/markdown_table.hpp"

namespace quadtune {
namespace {

ValidationFigures figures(std::size_t runs, std::size_t failures, double median, double worst,
                          double infeasible = 0.0) {
  ValidationFigures f;
  f.runs = runs;
  f.failures = failures;
  f.completed = runs - failures;
  f.failure_upper_95 = failures == 0 ? 1.0 - std::pow(0.05, 1.0 / static_cast<double>(runs)) : 0.5;
  f.median_L = median;
  f.worst_L = worst;
  f.infeasible_fraction = infeasible;
  for (const std::string& kind : validation_failure_kinds())
    f.reasons.emplace_back(kind, kind == "infeasible_current" ? failures : 0);
  return f;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

TEST(ValidationVerdict, AHigherHeldOutMedianThanTheBaseIsWorseAndSaysSoInWords) {
  // The numbers: tuned 90.06 against base 62.89 on the same draws, no failure.
  const ValidationFigures tuned = figures(200, 0, 90.06, 95.0, 0.38);
  const ValidationFigures base = figures(200, 0, 62.89, 70.0, 0.006);
  const ValidationVerdict v = validation_verdict(tuned, base, false, false, "the tuned gains");
  EXPECT_FALSE(v.failed);
  EXPECT_TRUE(v.higher_median);
  EXPECT_FALSE(v.more_failures);
  EXPECT_TRUE(v.worse_than_base());
  EXPECT_TRUE(v.refused());
  EXPECT_EQ(v.name(), "worse than base");
  ASSERT_TRUE(v.median_change);
  EXPECT_DOUBLE_EQ(*v.median_change, (90.06 - 62.89) / 62.89);
  const std::string percent =
      report::format_significant(std::round(100.0 * (90.06 - 62.89) / 62.89), 6);
  ASSERT_EQ(v.warnings().size(), 1u);
  const std::string w = v.warnings()[0];
  EXPECT_TRUE(w.starts_with("warning: the tuned gains cost " + percent +
                            " % more than the base gains on held-out perturbed flights; do not fly them"))
      << w;
  EXPECT_TRUE(contains(w, "tune on an uncertainty set: docs/robust.md")) << w;
  // Both sets' figures are shown side by side.
  const auto lines = v.figure_lines();
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_TRUE(lines[0].starts_with("tuned gains")) << lines[0];
  EXPECT_TRUE(contains(lines[0], "median L 90.06")) << lines[0];
  EXPECT_TRUE(lines[1].starts_with("base gains")) << lines[1];
  EXPECT_TRUE(contains(lines[1], "median L 62.89")) << lines[1];
}

TEST(ValidationVerdict, MoreFailuresThanTheBaseIsWorseEvenAtALowerMedian) {
  const ValidationVerdict v = validation_verdict(figures(200, 12, 50.0, 60.0), figures(200, 3, 62.0, 70.0),
                                                 false, true, "the tuned gains");
  EXPECT_TRUE(v.failed);
  EXPECT_TRUE(v.more_failures);
  EXPECT_FALSE(v.higher_median);
  EXPECT_TRUE(v.refused());
  ASSERT_EQ(v.warnings().size(), 1u);
  const std::string w = v.warnings()[0];
  EXPECT_TRUE(contains(w, "fail 12 of 200 held-out perturbed flights, the base gains 3")) << w;
  // The job already tuned on an uncertainty set: the advice says what else to do.
  EXPECT_TRUE(contains(w, "wider uncertainty set")) << w;
  EXPECT_TRUE(contains(v.headline(), "12 infeasible current")) << v.headline();
}

TEST(ValidationVerdict, AFailureRefusesASetThatIsBetterThanItsBase) {
  const ValidationVerdict v = validation_verdict(figures(200, 2, 50.0, 60.0), figures(200, 2, 62.0, 70.0),
                                                 false, false, "the tuned gains");
  EXPECT_FALSE(v.worse_than_base());
  EXPECT_TRUE(v.failed);
  EXPECT_TRUE(v.refused());
  EXPECT_EQ(v.name(), "failed");
  ASSERT_EQ(v.warnings().size(), 1u);
  EXPECT_TRUE(contains(v.warnings()[0], "2 of 200 held-out flights of the tuned gains failed")) << v.warnings()[0];
}

TEST(ValidationVerdict, NoFailureAndALowerMedianPasses) {
  const ValidationVerdict v = validation_verdict(figures(200, 0, 50.0, 60.0), figures(200, 0, 62.0, 70.0),
                                                 false, false, "the tuned gains");
  EXPECT_FALSE(v.refused());
  EXPECT_EQ(v.name(), "passed");
  EXPECT_TRUE(v.warnings().empty());
  EXPECT_TRUE(v.headline().starts_with("passed: 0 of 200 held-out runs failed")) << v.headline();
  const std::string less = report::format_significant(std::round(100.0 * 12.0 / 62.0), 6) + " % less";
  EXPECT_TRUE(contains(v.headline(), less)) << v.headline();
}

TEST(ValidationVerdict, TheBaseItselfAndNoBaseCompareNothing) {
  const ValidationVerdict same = validation_verdict(figures(50, 0, 62.0, 70.0), figures(50, 0, 62.0, 70.0),
                                                    true, false, "the gains");
  EXPECT_FALSE(same.base);
  EXPECT_FALSE(same.worse_than_base());
  EXPECT_TRUE(contains(same.headline(), "the job's base gains")) << same.headline();
  const ValidationVerdict alone = validation_verdict(figures(50, 0, 62.0, 70.0), std::nullopt, false, false,
                                                     "the gains");
  EXPECT_FALSE(alone.refused());
  EXPECT_EQ(alone.figure_lines().size(), 1u);
}

TEST(ValidationVerdict, ASummaryReadBackGivesTheSameVerdict) {
  const ValidationVerdict v = validation_verdict(figures(200, 4, 90.0, 95.0, 0.2), figures(200, 1, 62.0, 70.0),
                                                 false, true, "the tuned gains");
  const nlohmann::json j = verdict_summary_json(v);
  EXPECT_EQ(j["comparison"]["verdict"], "worse than base");
  EXPECT_EQ(j["comparison"]["refused"], true);
  EXPECT_EQ(j["failure_reasons"]["infeasible_current"], 4);
  const auto back = verdict_of_summary(j);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->headline(), v.headline());
  EXPECT_EQ(back->warnings(), v.warnings());
  EXPECT_EQ(back->figure_lines(), v.figure_lines());
  // The stored comparison is not trusted: the figures decide.
  nlohmann::json lying = j;
  lying["comparison"]["refused"] = false;
  lying["comparison"]["verdict"] = "passed";
  EXPECT_TRUE(verdict_of_summary(lying)->refused());
}

TEST(ValidationVerdict, OlderSummariesAndValidationsThatCouldNotRun) {
  // A best.json written before base comparisons: figures only, no base.
  const nlohmann::json old = {{"runs", 200},        {"failures", 0},           {"failure_upper_95", 0.0149},
                              {"median_L", 62.0},   {"worst_L", 63.0},         {"infeasible_fraction", 0.01},
                              {"seed", 2}};
  const auto v = verdict_of_summary(old);
  ASSERT_TRUE(v);
  EXPECT_FALSE(v->base);
  EXPECT_FALSE(v->refused());
  EXPECT_FALSE(verdict_of_summary(nlohmann::json{{"error", "the base gains could not build"}}));
  EXPECT_FALSE(verdict_of_summary(nlohmann::json()));
  EXPECT_TRUE(contains(joined(verdict_lines(*v)), "validation passed")) << joined(verdict_lines(*v));
}

}  // namespace
}  // namespace quadtune
