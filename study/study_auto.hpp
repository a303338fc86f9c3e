#pragma once
// The study's comparison of optimizers (TG-A, docs/reproduce.md#cuckoo-search-against-auto):
// every TG tuning (the paper's cuckoo search) done again by quadtune's default, `auto`, on the
// same job at the same number of evaluations. Both minimise the same objective (the tuner's L
// on the nominal plant) from the same untuned gains, so the lower best L is the better
// optimizer on that problem.
#include <string>
#include <vector>

#include "study/study.hpp"
#include "study/study_tables.hpp"

namespace quadtune {

struct AutoComparison {
  const TuningRecord* csa = nullptr;   ///< TG
  const TuningRecord* automatic = nullptr;  ///< TG-A of the same profile, controller, task, seed
  [[nodiscard]] double difference() const { return automatic->best_cost - csa->best_cost; }
};

/// Every TG tuning that has its TG-A, in the study's order (seed 1 first, then the repeats).
[[nodiscard]] std::vector<AutoComparison> auto_comparisons(const StudyResult& r);

/// tables/auto_vs_csa: per tuning, both best L, their difference and evaluations; empty
/// (no rows) when the study ran without TG-A.
[[nodiscard]] StudyTable auto_comparison_table(const StudyResult& r);

/// One paragraph: in how many tunings auto's best L is lower, the median and the extreme
/// differences [W]. Empty without TG-A.
[[nodiscard]] std::string auto_comparison_summary(const StudyResult& r);

}  // namespace quadtune
