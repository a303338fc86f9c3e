#include "tuner/evaluation/case_set.hpp"

#include <cmath>

#include "core/rng.hpp"
#include "core/stage_references.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/jobs/job_error.hpp"

namespace quadtune {

namespace {
// Keys so validation's noise never reuses a tuning stream.
constexpr std::uint64_t kValidationNoiseStream = 0x76616c6964ULL;  // "valid"
// The stream of a px4 draw's gust seed (only when the set draws the turbulence).
constexpr std::uint64_t kPx4DrawGustStream = 0x7078346775737473ULL;  // "px4gusts"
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

void CaseSet::add_px4_case(const JobSpec& job, const UncertaintySet& set, std::size_t scenario, std::size_t draw,
                           std::span<const double> row, double weight, std::string label) {
  auto c = std::make_unique<Px4Case>();
  c->airframe = job.px4->airframe;
  c->run = job.px4->scenarios[scenario].run;
  for (std::size_t k = 0; k < row.size(); ++k) {
    const UncertainTarget& t = *set.parameters[k].target;
    const double v = row[k];
    switch (t.field) {
      case SampleField::Airframe: c->airframe.*t.airframe = v; break;
      case SampleField::RotorPosition: {
        const auto [rotor, axis] = rotor_position_of(t);
        c->airframe.rotors[static_cast<std::size_t>(rotor)].position[axis] = v;
        break;
      }
      case SampleField::WindX: c->run.wind_ned.x() = v; break;
      case SampleField::WindY: c->run.wind_ned.y() = v; break;
      case SampleField::WindZ: c->run.wind_ned.z() = v; break;
      case SampleField::Turbulence: c->run.turbulence_w20 = v; break;
      case SampleField::MeasurementDelay: {
        // A delay is a whole number of plant steps: the drawn value rounds to the nearest.
        const double h = c->run.step_us * 1e-6;
        c->run.delay = std::round(v / h) * h;
        break;
      }
      default: break;  // the job reader admits no other key in a px4 job
    }
  }
  // Each draw its own gusts, as the paper model's draws (UncertaintySet::apply): otherwise every
  // draw would fly the same gust series, scaled.
  if (set.draws(SampleField::Turbulence))
    c->run.turbulence_seed = derive_seed(set.seed, {kPx4DrawGustStream, c->run.turbulence_seed, draw});
  if (auto e = c->airframe.validate())
    throw JobError(job.file.string() + ": draw " + std::to_string(draw + 1) + " of the uncertainty set: " + *e +
                   " (scenario '" + job.scenarios[scenario].label + "'; narrow its distribution)");
  add_case(scenario, draw, scenarios_[scenario].sample(), weight, std::move(label));
  cases_.back().px4 = c.get();
  px4_cases_.push_back(std::move(c));
}

CaseSet CaseSet::px4_cases(const JobSpec& job, const UncertaintySet& set, std::size_t runs, std::uint64_t seed,
                           bool validation) {
  CaseSet cs;
  const std::size_t S = job.scenarios.size();
  for (const JobScenario& js : job.scenarios) cs.add_scenario(js.scenario, UncertaintySet{});
  if (set.empty()) {
    // Without an uncertainty set a px4 run has no random input: validation's runs repeat the
    // nominal scenarios (run i on scenario i mod S), which is all there is to check.
    const std::size_t n = validation ? runs : S;
    for (std::size_t i = 0; i < n; ++i)
      cs.add_px4_case(job, set, i % S, validation ? i : 0, {}, validation ? 1.0 : job.scenarios[i].weight,
                      job.scenarios[i % S].label + (validation ? " run " + std::to_string(i + 1) : ""));
    return cs;
  }
  UncertaintySet drawn = set;
  if (validation) drawn.samples = runs;
  drawn.seed = seed;  // the draws' seed, which add_px4_case derives the gust seeds from
  const auto draws = drawn.draw(seed);
  if (validation) {
    for (std::size_t i = 0; i < runs; ++i)
      cs.add_px4_case(job, drawn, i % S, i, draws[i], 1.0, job.scenarios[i % S].label + " run " + std::to_string(i + 1));
  } else {
    for (std::size_t j = 0; j < S; ++j)
      for (std::size_t i = 0; i < draws.size(); ++i)
        cs.add_px4_case(job, drawn, j, i, draws[i], job.scenarios[j].weight,
                        job.scenarios[j].label + " draw " + std::to_string(i + 1));
  }
  return cs;
}

CaseSet CaseSet::for_tuning(const JobSpec& job) {
  if (job.px4) return px4_cases(job, job.uncertainty, 0, job.uncertainty.seed, false);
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
  if (job.px4) return px4_cases(job, job.uncertainty, runs, seed, true);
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
