#pragma once
// An uncertainty set ([uncertainty] in a job file, docs/jobs.md#uncertainty): distributions
// over what the true plant may be — physical parameters, noise level, wind — and how many
// scenarios to draw. The job draws them once from the set's own seed (a Latin hypercube mapped
// through each parameter's inverse CDF, docs/robust.md#sampling), and every candidate is scored
// on the same draws (common random numbers): comparisons are fair and a run is a function of
// its seeds, at any thread count and after a resume.
//
// With [[scenarios]]: each listed scenario is crossed with the N draws (weights kept). A drawn
// parameter replaces the scenario's true value (the perturbed preset's factor included);
// relative distributions are relative to the [vehicle] value, the controllers' model.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/enum_table.hpp"
#include "core/plant_sample.hpp"
#include "tuner/distribution.hpp"

namespace quadtune {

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
  double QuadParams::*param;       ///< a vehicle parameter, or nullptr
  int sample_field;                ///< when param is nullptr: 0 noise_variance, 1..3 wind x, y, z
  bool positive;                   ///< mass-like: every value must be > 0
  const char* unit;
};

/// Every key [uncertainty] accepts, in a fixed order.
[[nodiscard]] std::span<const UncertainTarget> uncertain_targets();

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
  /// noise seed is `scenario_seed` (so draws differ in noise as well, reproducibly).
  [[nodiscard]] PlantSample apply(const PlantSample& base, std::span<const double> row,
                                  std::uint64_t draw_seed, std::uint64_t scenario_seed,
                                  std::size_t i) const;
};

/// The [uncertainty] table: samples, seed, sampling, and one distribution key (a Custom field,
/// read by the job reader) per uncertain_targets() entry.
[[nodiscard]] const schema::Schema<UncertaintySet>& uncertainty_schema();

}  // namespace quadtune
