#pragma once
// An uncertainty set ([uncertainty] in a job file, docs/jobs.md#uncertainty): distributions
// over what the true plant may be — physical parameters, noise level, wind, the rotors' time
// constant, the measurement delay, the turbulence intensity and the start's offsets — and how
// many scenarios to draw. The job draws them once from the set's own seed (a Latin hypercube mapped
// through each parameter's inverse CDF, docs/robust.md#sampling), and every candidate is scored
// on the same draws (common random numbers): comparisons are fair and a run is a function of
// its seeds, at any thread count and after a resume.
//
// With [[scenarios]]: each listed scenario is crossed with the N draws (weights kept). A drawn
// parameter replaces the scenario's true value (the perturbed preset's factor included);
// relative distributions are relative to the [vehicle] value, the controllers' model. A set
// that draws the rotor lag, the delay or the turbulence switches that term on in every
// scenario's setup (terms_for), since a setup's switches hold for all of its draws.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/enum_table.hpp"
#include "core/plant_sample.hpp"
#include "core/px4/airframe.hpp"
#include "core/sim_setup.hpp"
#include "tuner/robust/distribution.hpp"

namespace quadtune {

/// A PlantSample field other than the true vehicle's parameters.
enum class SampleField {
  Vehicle,            ///< the target's `param` of the true vehicle
  NoiseVariance,
  WindX, WindY, WindZ,
  RotorTimeConstant,  ///< switches the rotor lag on
  MeasurementDelay,   ///< switches the delay on
  Turbulence,         ///< W20; switches the turbulence on (and draws a gust seed per draw)
  InitialX, InitialY, InitialZ,          ///< initial_position_offset
  InitialPhi, InitialTheta, InitialPsi,  ///< initial_attitude_offset
  RotorTimeConstantDown,  ///< the speed lag's slowing time constant (a speed-lag scenario's key)
  Airframe,           ///< the target's `airframe` field of a px4 job's true airframe
  RotorPosition,      ///< a px4 job's rotor hub coordinate, `rotor<i>_<x|y|z>` (rotor_position_of)
};

namespace schema {
template <class S>
struct Schema;
}

/// How the N draws cover the parameters' ranges.
enum class Sampling {
  LatinHypercube,  ///< N equally likely strata per parameter, each used once (docs/robust.md#sampling)
};
[[nodiscard]] const EnumTable<Sampling>& sampling_table();

/// Where a drawn value goes in a PlantSample.
struct UncertainTarget {
  const char* key;                 ///< as in the job file: "m", "Ixx", "noise_variance", "wind_x"
  double QuadParams::*param;       ///< a vehicle parameter (field Vehicle), or nullptr
  SampleField field;
  bool positive;                   ///< mass-like: every value must be > 0
  const char* unit;
  double px4::Airframe::*airframe = nullptr;  ///< an airframe field (field Airframe), or nullptr
};

/// Puts `value` where `target` says in `sample`.
void set_sample_field(PlantSample& sample, const UncertainTarget& target, double value);
/// The value at `target` in `sample` (what set_sample_field put there).
[[nodiscard]] double sample_field(const PlantSample& sample, const UncertainTarget& target);

/// Every key [uncertainty] accepts, in a fixed order.
[[nodiscard]] std::span<const UncertainTarget> uncertain_targets();
/// Which rotor (0..3) and axis (0..2) a RotorPosition target names: its key `rotor<1..4>_<x|y|z>`.
[[nodiscard]] std::pair<int, int> rotor_position_of(const UncertainTarget& target);

/// Every key [uncertainty] accepts in a px4 job (docs/px4.md#uncertainty): the airframe's
/// scalar fields, the wind and the measurement delay.
[[nodiscard]] std::span<const UncertainTarget> px4_uncertain_targets();

struct UncertainParameter {
  const UncertainTarget* target = nullptr;
  Distribution distribution{DistributionOptions{}};
};

/// [uncertainty] in a job file (uncertainty_schema()).
struct UncertaintySet {
  std::size_t samples = 0;          ///< N; 0 = no uncertainty set
  std::uint64_t seed = 1;           ///< the draws' seed, independent of the optimizer's
  Sampling sampling = Sampling::LatinHypercube;
  std::vector<UncertainParameter> parameters;

  [[nodiscard]] bool empty() const { return samples == 0; }

  /// The N draws from `seed`: row i holds one value per parameter.
  [[nodiscard]] std::vector<std::vector<double>> draw(std::uint64_t seed) const;

  /// `base` with row's values in place and the noise stream of draw i of a scenario whose own
  /// noise seed is `scenario_seed` (so draws differ in noise as well, reproducibly). When the
  /// set draws the turbulence, draw i also gets its own gust stream, derived from `draw_seed`,
  /// the base's gust seed and i; otherwise the base's gust seed is kept.
  [[nodiscard]] PlantSample apply(const PlantSample& base, std::span<const double> row,
                                  std::uint64_t draw_seed, std::uint64_t scenario_seed,
                                  std::size_t i) const;

  [[nodiscard]] bool draws(SampleField field) const;

  /// A scenario's switches with those this set's draws need: the rotor lag, the delay and the
  /// turbulence on when the set draws them. A set without those keys returns `terms` as is.
  [[nodiscard]] DisturbanceTerms terms_for(DisturbanceTerms terms) const;

  /// Whether every value the set can draw can run in a scenario whose own switches are `own`
  /// and whose setup is `setup` (its switches from terms_for(own)) on top of its sample `base`:
  /// each parameter's smallest and largest value, set alone in `base`, through
  /// setup.validate_sample with only that parameter's switch added to `own` (every constraint
  /// there is an interval of one field, so the ends decide, key by key). Empty when they can;
  /// else "uncertainty.<key> = <distribution>: reaches <value>, which cannot run: <why>".
  [[nodiscard]] std::optional<std::string> check_support(const SimSetup& setup,
                                                         DisturbanceTerms own,
                                                         const PlantSample& base) const;

  /// setup.validate_sample of a drawn sample (apply(base, row, ...)); when it fails, the
  /// message names the first key whose value alone fails (checked as in check_support):
  /// "uncertainty.<key> = <value> (draw <i + 1>): <why>".
  [[nodiscard]] std::optional<std::string> check_draw(const SimSetup& setup, DisturbanceTerms own,
                                                      const PlantSample& base,
                                                      const PlantSample& drawn,
                                                      std::span<const double> row,
                                                      std::size_t i) const;
};

/// The [uncertainty] table: samples, seed, sampling, and one distribution key (a Custom field,
/// read by the job reader) per uncertain_targets() entry.
[[nodiscard]] const schema::Schema<UncertaintySet>& uncertainty_schema();

}  // namespace quadtune
