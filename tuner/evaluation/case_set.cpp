#include "tuner/evaluation/case_set.hpp"

#include "core/rng.hpp"
#include "core/stage_references.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/jobs/job_error.hpp"

namespace quadtune {

namespace {
// Keys so validation's noise never reuses a tuning stream.
constexpr std::uint64_t kValidationNoiseStream = 0x76616c6964ULL;  // "valid"
}  // namespace

void CaseSet::add_scenario(const Scenario& s, const UncertaintySet& set) {
  scenarios_.push_back(s);
  auto setup = std::make_unique<SimSetup>(s.setup());
  setup->terms = set.terms_for(setup->terms);
  // Sampled once here, read by every run of the scenario (every candidate, draw and batch).
  setup->stage_references = StageReferences::sample(*setup);
  setups_.push_back(std::move(setup));
}

void CaseSet::add_draw(const JobSpec& job, const UncertaintySet& set, std::size_t scenario,
                       std::size_t i, std::span<const double> row, std::uint64_t seed,
                       double weight, std::string label) {
  const Scenario& s = scenarios_[scenario];
  const PlantSample base = s.sample();
  PlantSample drawn = set.apply(base, row, seed, s.seed, i);
  // The job's check of the supports makes this unreachable from a parsed job; a set built by
  // hand still never simulates a sample its setup cannot run.
  if (auto e = set.check_draw(*setups_[scenario], s.terms(), base, drawn, row, i))
    throw JobError(job.file.string() + ": " + *e + " (scenario '" + job.scenarios[scenario].label +
                   "')");
  add_case(scenario, i, std::move(drawn), weight, std::move(label));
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
  for (const JobScenario& js : job.scenarios) cs.add_scenario(js.scenario, job.uncertainty);
  if (job.uncertainty.empty()) {
    for (std::size_t j = 0; j < job.scenarios.size(); ++j)
      cs.add_case(j, 0, job.scenarios[j].scenario.sample(), job.scenarios[j].weight,
                  job.scenarios[j].label);
    return cs;
  }
  const auto draws = job.uncertainty.draw(job.uncertainty.seed);
  for (std::size_t j = 0; j < job.scenarios.size(); ++j)
    for (std::size_t i = 0; i < draws.size(); ++i)
      cs.add_draw(job, job.uncertainty, j, i, draws[i], job.uncertainty.seed,
                  job.scenarios[j].weight, job.scenarios[j].label + " draw " + std::to_string(i + 1));
  return cs;
}

CaseSet CaseSet::for_validation(const JobSpec& job, std::size_t runs, std::uint64_t seed) {
  CaseSet cs;
  const std::size_t S = job.scenarios.size();
  for (const JobScenario& js : job.scenarios) {
    Scenario s = js.scenario;
    if (job.uncertainty.empty() && s.plant == PlantCase::Nominal) s.plant = PlantCase::Perturbed;
    cs.add_scenario(s, job.uncertainty);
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
  for (std::size_t i = 0; i < runs; ++i)
    cs.add_draw(job, set, i % S, i, draws[i], seed, 1.0,
                job.scenarios[i % S].label + " run " + std::to_string(i + 1));
  return cs;
}

}  // namespace quadtune
