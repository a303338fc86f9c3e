#include "tuner/evaluation/lane_coverage.hpp"

#include "core/simd/lane_batch.hpp"
#include "tuner/evaluation/case_set.hpp"
#include "tuner/jobs/job.hpp"

namespace quadtune {

std::vector<std::string> outside_lanes(const CaseSet& cases, const JobSpec& job) {
  const auto count = [](std::size_t n) { return std::to_string(n) + (n == 1 ? " case" : " cases"); };
  if (!lanes_enabled())
    return {"every case (" + count(cases.size()) + ") runs one at a time: the lanes are off (--simd off)"};
  const std::vector<std::size_t> per_scenario = cases.cases_per_scenario();
  std::vector<std::string> out;
  for (std::size_t s = 0; s < per_scenario.size(); ++s) {
    if (per_scenario[s] == 0) continue;
    if (const auto why = lanes_unsupported(cases.setup(s)))
      out.push_back("scenario \"" + job.scenarios[s].label + "\" (" + count(per_scenario[s]) +
                    ") runs one run at a time, outside the SIMD lanes: " + *why);
  }
  return out;
}

}  // namespace quadtune
