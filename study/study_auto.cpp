#include "study/study_auto.hpp"

#include <algorithm>

#include "report/markdown_table.hpp"

namespace quadtune {

std::vector<AutoComparison> auto_comparisons(const StudyResult& r) {
  std::vector<AutoComparison> out;
  for (const auto* list : {&r.tunings, &r.repeats})
    for (const TuningRecord& tg : *list)
      for (const TuningRecord& ta : r.auto_tunings)
        if (ta.profile == tg.profile && ta.controller == tg.controller && ta.task == tg.task &&
            ta.repeat == tg.repeat)
          out.push_back({&tg, &ta});
  return out;
}

StudyTable auto_comparison_table(const StudyResult& r) {
  StudyTable t;
  t.stem = "auto_vs_csa";
  t.title = "Cuckoo search (TG, the paper's optimizer) against auto (TG-A) on the same tuning jobs";
  t.note = "csa_L and auto_L: the best tuner's L (nominal plant, the TG objective) each optimizer "
           "found from the untuned gains; difference = auto_L - csa_L [W] (negative: auto found "
           "lower); evaluations: what each used (auto gets cuckoo search's count as its budget); "
           "seed = the optimizer seed of K.";
  t.md_digits = 8;
  t.header = {"profile", "task", "controller", "seed", "csa_L", "auto_L", "difference [W]",
              "csa evaluations", "auto evaluations"};
  for (const AutoComparison& c : auto_comparisons(r))
    t.rows.push_back({c.csa->profile, std::string(task_kind_name(c.csa->task)),
                      std::string(controller_kind_label(c.csa->controller)), static_cast<double>(c.csa->repeat),
                      c.csa->best_cost, c.automatic->best_cost, c.difference(),
                      static_cast<double>(c.csa->evaluations), static_cast<double>(c.automatic->evaluations)});
  return t;
}

std::string auto_comparison_summary(const StudyResult& r) {
  const std::vector<AutoComparison> all = auto_comparisons(r);
  if (all.empty()) return "";
  std::vector<double> d;
  long lower = 0;
  for (const AutoComparison& c : all) {
    d.push_back(c.difference());
    if (c.difference() < 0) ++lower;
  }
  std::sort(d.begin(), d.end());
  const std::size_t n = d.size();
  const double median = n % 2 ? d[n / 2] : 0.5 * (d[n / 2 - 1] + d[n / 2]);
  auto w = [](double v) { return report::format_significant(v, 4) + " W"; };
  return "On the same " + std::to_string(n) + " tuning jobs at the same number of evaluations, auto's best L "
         "is lower than cuckoo search's in " + std::to_string(lower) + " of " + std::to_string(n) +
         "; the difference auto - csa has median " + w(median) + ", from " + w(d.front()) + " to " +
         w(d.back()) + " (tables/auto_vs_csa).";
}

}  // namespace quadtune
