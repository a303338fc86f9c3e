#include "tuner/uncertainty_set.hpp"

#include "core/rng.hpp"
#include "core/schema.hpp"
#include "tuner/parameter_draw.hpp"

namespace quadtune {

namespace {
// A fixed key so a draw's noise stream never coincides with the scenario's own.
constexpr std::uint64_t kDrawNoiseStream = 0x647261776e6fULL;  // "drawno"

constexpr UncertainTarget kTargets[] = {
    {"m", &QuadParams::m, -1, true, "kg"},
    {"Ixx", &QuadParams::Ixx, -1, true, "kg m^2"},
    {"Iyy", &QuadParams::Iyy, -1, true, "kg m^2"},
    {"Izz", &QuadParams::Izz, -1, true, "kg m^2"},
    {"I_r", &QuadParams::I_r, -1, true, "kg m^2"},
    {"b", &QuadParams::b, -1, true, "N s^2"},
    {"d", &QuadParams::d, -1, true, "N m s^2"},
    {"L", &QuadParams::L, -1, true, "m"},
    {"k_m", &QuadParams::k_m, -1, true, "N m/A"},
    {"c_v", &QuadParams::c_v, -1, true, "N m s"},
    {"R_a", &QuadParams::R_a, -1, true, "ohm"},
    {"k1e", &QuadParams::k1e, -1, true, "N s/m"},
    {"k2e", &QuadParams::k2e, -1, true, "N m s"},
    {"k3e", &QuadParams::k3e, -1, true, "N m s"},
    {"k4e", &QuadParams::k4e, -1, true, "N m s"},
    {"noise_variance", nullptr, 0, false, "m^2, rad^2"},
    {"wind_x", nullptr, 1, false, "m/s"},
    {"wind_y", nullptr, 2, false, "m/s"},
    {"wind_z", nullptr, 3, false, "m/s"},
};
}  // namespace

std::span<const UncertainTarget> uncertain_targets() { return kTargets; }

const EnumTable<Sampling>& sampling_table() {
  static const EnumTable<Sampling> t({
      {Sampling::LatinHypercube, "lhs", "Latin hypercube: N equally likely strata per parameter, each used once"},
  });
  return t;
}

const schema::Schema<UncertaintySet>& uncertainty_schema() {
  using namespace schema;
  using U = UncertaintySet;
  static const Schema<U> s = [] {
    Schema<U> sc{"uncertainty",
                 {
                     integer("samples", &U::samples, at_least(1), "N, the number of draws").mandatory(),
                     integer("seed", &U::seed, at_least(0),
                             "the draws' seed, independent of the optimizer's `seed`"),
                     enumeration("sampling", &U::sampling, &sampling_table,
                                 "how the draws cover the ranges (the only method)"),
                 },
                 {}};
    for (const UncertainTarget& t : kTargets) {
      if (t.param)
        sc.fields.push_back(custom<U>(t.key, "distribution", "", "support > 0", t.unit,
                                      "the true vehicle's value of this `[vehicle]` key"));
      else if (t.sample_field == 0)
        sc.fields.push_back(custom<U>(t.key, "distribution", "", "", t.unit,
                                      "measurement noise level (scenarios with noise on only)"));
      else
        sc.fields.push_back(custom<U>(t.key, "distribution (absolute)", "", "", t.unit,
                                      "constant wind (scenarios with drag on only)"));
    }
    return sc;
  }();
  return s;
}

std::vector<std::vector<double>> UncertaintySet::draw(std::uint64_t s) const {
  std::vector<Distribution> d;
  for (const UncertainParameter& p : parameters) d.push_back(p.distribution);
  return draw_parameters(d, samples, s);
}

PlantSample UncertaintySet::apply(const PlantSample& base, std::span<const double> row,
                                  std::uint64_t draw_seed, std::uint64_t scenario_seed,
                                  std::size_t i) const {
  PlantSample s = base;
  for (std::size_t j = 0; j < parameters.size(); ++j) {
    const UncertainTarget& t = *parameters[j].target;
    if (t.param) s.truth.*t.param = row[j];
    else if (t.sample_field == 0) s.noise_variance = row[j];
    else s.wind_I[t.sample_field - 1] = row[j];
  }
  s.noise_seed = derive_seed(draw_seed, {kDrawNoiseStream, scenario_seed, i});
  return s;
}

}  // namespace quadtune
