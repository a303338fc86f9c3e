#include "tuner/robust/uncertainty_set.hpp"

#include <algorithm>
#include <iterator>
#include <sstream>
#include <string_view>

#include "core/rng.hpp"
#include "core/schema.hpp"
#include "tuner/robust/parameter_draw.hpp"

namespace quadtune {

namespace {
// A fixed key so a draw's noise stream never coincides with the scenario's own.
constexpr std::uint64_t kDrawNoiseStream = 0x647261776e6fULL;  // "drawno"
// The same for a draw's gust stream (only when the set draws the turbulence).
constexpr std::uint64_t kDrawGustStream = 0x6472617767757374ULL;  // "drawgust"

// The first kEffectKeys keys take the Latin hypercube column of their place among the drawn
// keys in this order (as they always have); the keys from rotor_time_constant on each take a
// fixed column of their own, kOwnColumns + their index. So adding any key to a job leaves the
// draws of its other keys unchanged, and a job without the later keys draws as before. New
// keys go at the end.
constexpr std::size_t kEffectKeys = 19;
constexpr std::uint64_t kOwnColumns = 1000;
constexpr UncertainTarget kTargets[] = {
    {"m", &QuadParams::m, SampleField::Vehicle, true, "kg", nullptr},
    {"Ixx", &QuadParams::Ixx, SampleField::Vehicle, true, "kg m^2", nullptr},
    {"Iyy", &QuadParams::Iyy, SampleField::Vehicle, true, "kg m^2", nullptr},
    {"Izz", &QuadParams::Izz, SampleField::Vehicle, true, "kg m^2", nullptr},
    {"I_r", &QuadParams::I_r, SampleField::Vehicle, true, "kg m^2", nullptr},
    {"b", &QuadParams::b, SampleField::Vehicle, true, "N s^2", nullptr},
    {"d", &QuadParams::d, SampleField::Vehicle, true, "N m s^2", nullptr},
    {"L", &QuadParams::L, SampleField::Vehicle, true, "m", nullptr},
    {"k_m", &QuadParams::k_m, SampleField::Vehicle, true, "N m/A", nullptr},
    {"c_v", &QuadParams::c_v, SampleField::Vehicle, true, "N m s", nullptr},
    {"R_a", &QuadParams::R_a, SampleField::Vehicle, true, "ohm", nullptr},
    {"k1e", &QuadParams::k1e, SampleField::Vehicle, true, "N s/m", nullptr},
    {"k2e", &QuadParams::k2e, SampleField::Vehicle, true, "N m s", nullptr},
    {"k3e", &QuadParams::k3e, SampleField::Vehicle, true, "N m s", nullptr},
    {"k4e", &QuadParams::k4e, SampleField::Vehicle, true, "N m s", nullptr},
    {"noise_variance", nullptr, SampleField::NoiseVariance, false, "m^2, rad^2", nullptr},
    {"wind_x", nullptr, SampleField::WindX, false, "m/s", nullptr},
    {"wind_y", nullptr, SampleField::WindY, false, "m/s", nullptr},
    {"wind_z", nullptr, SampleField::WindZ, false, "m/s", nullptr},
    {"rotor_time_constant", nullptr, SampleField::RotorTimeConstant, false, "s", nullptr},
    {"measurement_delay", nullptr, SampleField::MeasurementDelay, false, "s", nullptr},
    {"turbulence", nullptr, SampleField::Turbulence, false, "m/s", nullptr},
    {"initial_x", nullptr, SampleField::InitialX, false, "m", nullptr},
    {"initial_y", nullptr, SampleField::InitialY, false, "m", nullptr},
    {"initial_z", nullptr, SampleField::InitialZ, false, "m", nullptr},
    {"initial_phi", nullptr, SampleField::InitialPhi, false, "rad", nullptr},
    {"initial_theta", nullptr, SampleField::InitialTheta, false, "rad", nullptr},
    {"initial_psi", nullptr, SampleField::InitialPsi, false, "rad", nullptr},
    {"rotor_time_constant_down", nullptr, SampleField::RotorTimeConstantDown, false, "s", nullptr},
};
// A px4 job's keys: its airframe's fields, named as the [airframe] table names them, the wind
// (NED) and the delay. Each takes a fixed design column of its own (kPx4Columns + its index),
// so adding a key leaves the others' draws unchanged. New keys go at the end.
constexpr std::uint64_t kPx4Columns = 2000;
constexpr UncertainTarget kPx4Targets[] = {
    {"mass", nullptr, SampleField::Airframe, true, "kg", &px4::Airframe::mass},
    {"Ixx", nullptr, SampleField::Airframe, true, "kg m^2", &px4::Airframe::Ixx},
    {"Iyy", nullptr, SampleField::Airframe, true, "kg m^2", &px4::Airframe::Iyy},
    {"Izz", nullptr, SampleField::Airframe, true, "kg m^2", &px4::Airframe::Izz},
    {"k_T", nullptr, SampleField::Airframe, true, "N/(rad/s)^2", &px4::Airframe::k_T},
    {"k_m", nullptr, SampleField::Airframe, true, "m", &px4::Airframe::k_m},
    {"omega_max", nullptr, SampleField::Airframe, true, "rad/s", &px4::Airframe::omega_max},
    {"tau_up", nullptr, SampleField::Airframe, true, "s", &px4::Airframe::tau_up},
    {"tau_down", nullptr, SampleField::Airframe, true, "s", &px4::Airframe::tau_down},
    {"esc_min", nullptr, SampleField::Airframe, false, "rad/s", &px4::Airframe::esc_min},
    {"esc_max", nullptr, SampleField::Airframe, true, "rad/s", &px4::Airframe::esc_max},
    {"c_d", nullptr, SampleField::Airframe, true, "N/(rad/s)/(m/s)", &px4::Airframe::c_d},
    {"c_r", nullptr, SampleField::Airframe, true, "N m/(rad/s)/(m/s)", &px4::Airframe::c_r},
    {"K_t", nullptr, SampleField::Airframe, true, "N m/A", &px4::Airframe::K_t},
    {"R_a", nullptr, SampleField::Airframe, true, "ohm", &px4::Airframe::R_a},
    {"wind_x", nullptr, SampleField::WindX, false, "m/s (north)", nullptr},
    {"wind_y", nullptr, SampleField::WindY, false, "m/s (east)", nullptr},
    {"wind_z", nullptr, SampleField::WindZ, false, "m/s (down)", nullptr},
    {"measurement_delay", nullptr, SampleField::MeasurementDelay, false, "s", nullptr},
    {"turbulence", nullptr, SampleField::Turbulence, false, "m/s (W20)", nullptr},
    // The hubs' positions, body FRD from the CG (rotor i is PX4's motor i).
    {"rotor1_x", nullptr, SampleField::RotorPosition, false, "m", nullptr},
    {"rotor1_y", nullptr, SampleField::RotorPosition, false, "m", nullptr},
    {"rotor1_z", nullptr, SampleField::RotorPosition, false, "m", nullptr},
    {"rotor2_x", nullptr, SampleField::RotorPosition, false, "m", nullptr},
    {"rotor2_y", nullptr, SampleField::RotorPosition, false, "m", nullptr},
    {"rotor2_z", nullptr, SampleField::RotorPosition, false, "m", nullptr},
    {"rotor3_x", nullptr, SampleField::RotorPosition, false, "m", nullptr},
    {"rotor3_y", nullptr, SampleField::RotorPosition, false, "m", nullptr},
    {"rotor3_z", nullptr, SampleField::RotorPosition, false, "m", nullptr},
    {"rotor4_x", nullptr, SampleField::RotorPosition, false, "m", nullptr},
    {"rotor4_y", nullptr, SampleField::RotorPosition, false, "m", nullptr},
    {"rotor4_z", nullptr, SampleField::RotorPosition, false, "m", nullptr},
};
}  // namespace

static_assert(std::string_view(kTargets[kEffectKeys].key) == "rotor_time_constant");

std::span<const UncertainTarget> uncertain_targets() { return kTargets; }
std::span<const UncertainTarget> px4_uncertain_targets() { return kPx4Targets; }

std::pair<int, int> rotor_position_of(const UncertainTarget& t) {
  const std::string_view k = t.key;  // "rotor<i>_<axis>"
  return {k[5] - '1', k[7] - 'x'};
}

void set_sample_field(PlantSample& s, const UncertainTarget& t, double v) {
  switch (t.field) {
    case SampleField::Vehicle: s.truth.*t.param = v; break;
    case SampleField::NoiseVariance: s.noise_variance = v; break;
    case SampleField::WindX: s.wind_I[0] = v; break;
    case SampleField::WindY: s.wind_I[1] = v; break;
    case SampleField::WindZ: s.wind_I[2] = v; break;
    case SampleField::RotorTimeConstant: s.rotor_time_constant = v; break;
    case SampleField::MeasurementDelay: s.measurement_delay = v; break;
    case SampleField::Turbulence: s.turbulence_w20 = v; break;
    case SampleField::InitialX: s.initial_position_offset[0] = v; break;
    case SampleField::InitialY: s.initial_position_offset[1] = v; break;
    case SampleField::InitialZ: s.initial_position_offset[2] = v; break;
    case SampleField::InitialPhi: s.initial_attitude_offset[0] = v; break;
    case SampleField::InitialTheta: s.initial_attitude_offset[1] = v; break;
    case SampleField::InitialPsi: s.initial_attitude_offset[2] = v; break;
    case SampleField::RotorTimeConstantDown: s.rotor_time_constant_down = v; break;
    case SampleField::RotorPosition: break;
    case SampleField::Airframe: break;  // a px4 job's: its case holds the airframe (tuner/jobs/px4_job.hpp)
  }
}

double sample_field(const PlantSample& s, const UncertainTarget& t) {
  switch (t.field) {
    case SampleField::Vehicle: return s.truth.*t.param;
    case SampleField::NoiseVariance: return s.noise_variance;
    case SampleField::WindX: return s.wind_I[0];
    case SampleField::WindY: return s.wind_I[1];
    case SampleField::WindZ: return s.wind_I[2];
    case SampleField::RotorTimeConstant: return s.rotor_time_constant;
    case SampleField::MeasurementDelay: return s.measurement_delay;
    case SampleField::Turbulence: return s.turbulence_w20;
    case SampleField::InitialX: return s.initial_position_offset[0];
    case SampleField::InitialY: return s.initial_position_offset[1];
    case SampleField::InitialZ: return s.initial_position_offset[2];
    case SampleField::InitialPhi: return s.initial_attitude_offset[0];
    case SampleField::InitialTheta: return s.initial_attitude_offset[1];
    case SampleField::InitialPsi: return s.initial_attitude_offset[2];
    case SampleField::RotorTimeConstantDown: return s.rotor_time_constant_down;
    case SampleField::Airframe: return 0.0;
    case SampleField::RotorPosition: return 0.0;
  }
  return 0.0;
}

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
      else if (t.field == SampleField::NoiseVariance)
        sc.fields.push_back(custom<U>(t.key, "distribution", "", "", t.unit,
                                      "measurement noise level (scenarios with noise on only)"));
      else if (t.field == SampleField::WindX || t.field == SampleField::WindY ||
               t.field == SampleField::WindZ)
        sc.fields.push_back(custom<U>(t.key, "distribution (absolute)", "", "", t.unit,
                                      "constant wind (scenarios with drag on only)"));
      else if (t.field == SampleField::RotorTimeConstant)
        sc.fields.push_back(custom<U>(t.key, "distribution (absolute)", "", ">= `[simulation] step`",
                                      t.unit, "rotor lag time constant; switches the lag on "
                                              "(docs/model.md#rotor-lag)"));
      else if (t.field == SampleField::MeasurementDelay)
        sc.fields.push_back(custom<U>(t.key, "distribution (absolute)", "", "in [0, 0.1]", t.unit,
                                      "measurement delay; switches the delay on, so a drawn 0 is "
                                      "a held measurement (docs/model.md#measurement-delay)"));
      else if (t.field == SampleField::Turbulence)
        sc.fields.push_back(custom<U>(t.key, "distribution (absolute)", "", ">= 0", t.unit,
                                      "Dryden W20, a gust stream per draw; scenarios with drag on "
                                      "only (docs/model.md#dryden-turbulence)"));
      else if (t.field == SampleField::InitialX || t.field == SampleField::InitialY ||
               t.field == SampleField::InitialZ)
        sc.fields.push_back(custom<U>(t.key, "distribution (absolute)", "", "", t.unit,
                                      "offset of the start position (`initial_position_offset`)"));
      else if (t.field == SampleField::RotorTimeConstantDown)
        sc.fields.push_back(custom<U>(t.key, "distribution (absolute)", "", ">= `[simulation] step`",
                                      t.unit, "the speed lag's time constant while slowing down "
                                              "(scenarios with rotor_lag = \"speed\"; "
                                              "docs/model.md#rotor-lag)"));
      else
        sc.fields.push_back(custom<U>(t.key, "distribution (absolute)", "",
                                      t.field == SampleField::InitialPsi ? "" : "in (-pi/2, pi/2)",
                                      t.unit,
                                      "offset of the start attitude (`initial_attitude_offset`)"));
    }
    return sc;
  }();
  return s;
}

std::vector<std::vector<double>> UncertaintySet::draw(std::uint64_t s) const {
  std::vector<Distribution> d;
  std::vector<std::uint64_t> columns;
  std::uint64_t place = 0;
  for (const UncertainParameter& p : parameters) {
    d.push_back(p.distribution);
    const auto px4 = std::find_if(std::begin(kPx4Targets), std::end(kPx4Targets),
                                  [&](const UncertainTarget& t) { return &t == p.target; });
    if (px4 != std::end(kPx4Targets)) {
      columns.push_back(kPx4Columns + static_cast<std::uint64_t>(px4 - std::begin(kPx4Targets)));
      continue;
    }
    std::size_t index = 0;
    while (index < std::size(kTargets) && std::string_view(kTargets[index].key) != p.target->key) ++index;
    columns.push_back(index < kEffectKeys ? place++ : kOwnColumns + index);
  }
  return draw_parameters(d, columns, samples, s);
}

bool UncertaintySet::draws(SampleField field) const {
  for (const UncertainParameter& p : parameters)
    if (p.target->field == field) return true;
  return false;
}

PlantSample UncertaintySet::apply(const PlantSample& base, std::span<const double> row,
                                  std::uint64_t draw_seed, std::uint64_t scenario_seed,
                                  std::size_t i) const {
  PlantSample s = base;
  for (std::size_t j = 0; j < parameters.size(); ++j) set_sample_field(s, *parameters[j].target, row[j]);
  s.noise_seed = derive_seed(draw_seed, {kDrawNoiseStream, scenario_seed, i});
  if (draws(SampleField::Turbulence))
    s.turbulence_seed = derive_seed(draw_seed, {kDrawGustStream, base.turbulence_seed, i});
  return s;
}

namespace {

/// `t` with the switch a drawn `field` needs.
DisturbanceTerms switched_for(DisturbanceTerms t, SampleField field) {
  if (field == SampleField::RotorTimeConstant) t.rotor_lag = true;
  if (field == SampleField::MeasurementDelay) t.delay = true;
  if (field == SampleField::Turbulence) t.turbulence = true;
  return t;
}

/// The error of `value` of parameter `p` set alone in `base`, under `setup` with only p's
/// switch added to `own`.
std::optional<std::string> alone(const SimSetup& setup, DisturbanceTerms own,
                                 const PlantSample& base, const UncertainParameter& p,
                                 double value) {
  SimSetup one = setup;
  one.terms = switched_for(own, p.target->field);
  PlantSample s = base;
  set_sample_field(s, *p.target, value);
  return one.validate_sample(s);
}

std::string short_number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace

DisturbanceTerms UncertaintySet::terms_for(DisturbanceTerms t) const {
  for (const UncertainParameter& p : parameters) t = switched_for(t, p.target->field);
  return t;
}

std::optional<std::string> UncertaintySet::check_support(const SimSetup& setup,
                                                         DisturbanceTerms own,
                                                         const PlantSample& base) const {
  for (const UncertainParameter& p : parameters)
    for (const double v : {p.distribution.lower(), p.distribution.upper()})
      if (auto e = alone(setup, own, base, p, v))
        return "uncertainty." + std::string(p.target->key) + " = " + p.distribution.describe() +
               ": reaches " + short_number(v) + ", which cannot run: " + *e;
  return std::nullopt;
}

std::optional<std::string> UncertaintySet::check_draw(const SimSetup& setup, DisturbanceTerms own,
                                                      const PlantSample& base,
                                                      const PlantSample& drawn,
                                                      std::span<const double> row,
                                                      std::size_t i) const {
  auto e = setup.validate_sample(drawn);
  if (!e) return std::nullopt;
  for (std::size_t j = 0; j < parameters.size(); ++j)
    if (auto ej = alone(setup, own, base, parameters[j], row[j]))
      return "uncertainty." + std::string(parameters[j].target->key) + " = " +
             short_number(row[j]) + " (draw " + std::to_string(i + 1) + "): " + *ej;
  return "uncertainty: draw " + std::to_string(i + 1) + ": " + *e;
}

}  // namespace quadtune
