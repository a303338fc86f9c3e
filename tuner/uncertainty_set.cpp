#include "tuner/uncertainty_set.hpp"

#include "core/rng.hpp"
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
