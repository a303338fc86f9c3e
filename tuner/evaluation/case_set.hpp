#pragma once
// The scenario cases an objective scores every candidate on: one SimSetup per job scenario
// (built once), and one ScenarioCase per (scenario, draw) pair. Tuning crosses each
// [[scenarios]] entry with the uncertainty set's N draws (or takes it alone without a set);
// validation draws a held-out set (docs/jobs.md#uncertainty, #validation).
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/scenario.hpp"
#include "tuner/evaluation/simulation_backend.hpp"
#include "tuner/robust/uncertainty_set.hpp"

namespace quadtune {

struct JobSpec;

class CaseSet {
 public:
  CaseSet() = default;
  CaseSet(CaseSet&&) = default;             // moving keeps the setups' addresses
  CaseSet& operator=(CaseSet&&) = default;
  CaseSet(const CaseSet&) = delete;         // a copy's cases would point into the original
  CaseSet& operator=(const CaseSet&) = delete;

  [[nodiscard]] std::size_t size() const { return cases_.size(); }
  [[nodiscard]] const std::vector<ScenarioCase>& cases() const { return cases_; }
  [[nodiscard]] const std::vector<double>& weights() const { return weights_; }
  [[nodiscard]] const std::vector<std::string>& labels() const { return labels_; }
  /// Which job scenario (index into the set's scenarios) and which draw a case is.
  [[nodiscard]] std::size_t scenario_of(std::size_t c) const { return scenario_[c]; }
  [[nodiscard]] std::size_t draw_of(std::size_t c) const { return draw_[c]; }
  /// How many cases each scenario has (they share its setup: what one lane batch can hold).
  [[nodiscard]] std::vector<std::size_t> cases_per_scenario() const {
    std::vector<std::size_t> n(scenarios_.size(), 0);
    for (std::size_t s : scenario_) ++n[s];
    return n;
  }
  /// The scenarios the setups were built from (for reports and reproduction).
  [[nodiscard]] const std::vector<Scenario>& scenarios() const { return scenarios_; }
  [[nodiscard]] const SimSetup& setup(std::size_t s) const { return *setups_[s]; }

  /// Tuning: every job scenario x the uncertainty set's draws from its own seed.
  static CaseSet for_tuning(const JobSpec& job);

  /// Validation: `runs` runs from `seed`; run i is on job scenario i mod S. With an
  /// uncertainty set, run i takes draw i of a fresh set of `runs` draws; without one, the
  /// scenario under the paper's perturbation (plant = "perturbed") with a fresh noise seed.
  static CaseSet for_validation(const JobSpec& job, std::size_t runs, std::uint64_t seed);

 private:
  /// The scenario's setup, with the switches the set's draws need (UncertaintySet::terms_for).
  void add_scenario(const Scenario& s, const UncertaintySet& set);
  /// Draw i of the set (values `row`, from `seed`) on scenario `scenario`, checked against its
  /// setup: a sample the setup cannot run throws JobError naming the key.
  void add_draw(const JobSpec& job, const UncertaintySet& set, std::size_t scenario,
                std::size_t i, std::span<const double> row, std::uint64_t seed, double weight,
                std::string label);
  void add_case(std::size_t scenario, std::size_t draw, PlantSample sample, double weight,
                std::string label);
  /// A px4 job's case: scenario j's run with draw `row` of `set` (none: the nominal airframe).
  void add_px4_case(const JobSpec& job, const UncertaintySet& set, std::size_t scenario, std::size_t draw,
                    std::span<const double> row, double weight, std::string label);
  static CaseSet px4_cases(const JobSpec& job, const UncertaintySet& set, std::size_t runs, std::uint64_t seed,
                           bool validation);

  std::vector<Scenario> scenarios_;
  std::vector<std::unique_ptr<SimSetup>> setups_;  // stable addresses for the cases
  std::vector<std::unique_ptr<Px4Case>> px4_cases_;  // the same for a px4 job's cases
  std::vector<ScenarioCase> cases_;
  std::vector<double> weights_;
  std::vector<std::string> labels_;
  std::vector<std::size_t> scenario_, draw_;
};

}  // namespace quadtune
