#include "tuner/case_set.hpp"

#include "core/rng.hpp"
#include "tuner/job.hpp"

namespace quadtune {

namespace {
// Keys so validation's noise never reuses a tuning stream.
constexpr std::uint64_t kValidationNoiseStream = 0x76616c6964ULL;  // "valid"
}  // namespace

void CaseSet::add_scenario(const Scenario& s) {
  scenarios_.push_back(s);
  setups_.push_back(std::make_unique<SimSetup>(s.setup()));
}

void CaseSet::add_case(std::size_t scenario, std::size_t draw, PlantSample sample, double weight,
                       std::string label) {
  cases_.push_back({setups_[scenario].get(), std::move(sample)});
  weights_.push_back(weight);
  labels_.push_back(std::move(label));
  scenario_.push_back(scenario);
  draw_.push_back(draw);
}

CaseSet CaseSet::for_tuning(const JobSpec& job) {
  CaseSet cs;
  for (const JobScenario& js : job.scenarios) cs.add_scenario(js.scenario);
  if (job.uncertainty.empty()) {
    for (std::size_t j = 0; j < job.scenarios.size(); ++j)
      cs.add_case(j, 0, job.scenarios[j].scenario.sample(), job.scenarios[j].weight,
                  job.scenarios[j].label);
    return cs;
  }
  const auto draws = job.uncertainty.draw(job.uncertainty.seed);
  for (std::size_t j = 0; j < job.scenarios.size(); ++j) {
    const Scenario& s = job.scenarios[j].scenario;
    for (std::size_t i = 0; i < draws.size(); ++i)
      cs.add_case(j, i, job.uncertainty.apply(s.sample(), draws[i], job.uncertainty.seed, s.seed, i),
                  job.scenarios[j].weight, job.scenarios[j].label + " draw " + std::to_string(i + 1));
  }
  return cs;
}

CaseSet CaseSet::for_validation(const JobSpec& job, std::size_t runs, std::uint64_t seed) {
  CaseSet cs;
  const std::size_t S = job.scenarios.size();
  for (const JobScenario& js : job.scenarios) {
    Scenario s = js.scenario;
    if (job.uncertainty.empty() && s.plant == PlantCase::Nominal) s.plant = PlantCase::Perturbed;
    cs.add_scenario(s);
  }
  if (job.uncertainty.empty()) {
    for (std::size_t i = 0; i < runs; ++i) {
      PlantSample p = cs.scenarios_[i % S].sample();
      p.noise_seed = derive_seed(seed, {kValidationNoiseStream, i});
      cs.add_case(i % S, i, p, 1.0, job.scenarios[i % S].label + " run " + std::to_string(i + 1));
    }
    return cs;
  }
  UncertaintySet set = job.uncertainty;
  set.samples = runs;
  const auto draws = set.draw(seed);
  for (std::size_t i = 0; i < runs; ++i) {
    const Scenario& s = cs.scenarios_[i % S];
    cs.add_case(i % S, i, set.apply(s.sample(), draws[i], seed, s.seed, i), 1.0,
                job.scenarios[i % S].label + " run " + std::to_string(i + 1));
  }
  return cs;
}

}  // namespace quadtune
