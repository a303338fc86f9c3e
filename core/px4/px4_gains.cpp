#include "core/px4/px4_gains.hpp"

#include <cmath>
#include <stdexcept>

#include "core/format.hpp"
#include "core/px4/params_file.hpp"

namespace quadtune::px4 {

std::vector<std::string> gain_set_names() {
  std::vector<std::string> names;
  for (const ParamInfo& p : parameter_table()) names.push_back(p.name);
  return names;
}

ParamSet params_of(const GainSet& g) {
  ParamSet p = x500_params();
  for (std::size_t i = 0; i < g.names.size(); ++i) {
    if (!find_parameter(g.names[i]))
      throw std::invalid_argument("px4." + g.names[i] + ": not a PX4 parameter the px4 controller reads");
    p.set(g.names[i], g.values[static_cast<Eigen::Index>(i)]);
  }
  return p;
}

GainSet gain_set_of(const ParamSet& p, std::string name, std::string source) {
  GainSet g;
  g.controller = ControllerKind::PX4;
  g.names = gain_set_names();
  g.values.resize(static_cast<Eigen::Index>(g.names.size()));
  for (std::size_t i = 0; i < g.names.size(); ++i) g.values[static_cast<Eigen::Index>(i)] = p.value(g.names[i]);
  g.name = std::move(name);
  g.source = std::move(source);
  return g;
}

GainSet x500_gain_set() {
  return gain_set_of(x500_params(), "x500 defaults",
                     "PX4 v1.16.2's defaults with the Gazebo x500's boot values (docs/px4.md#the-x500)");
}

GainSet read_params_gain_set(const std::filesystem::path& file) {
  ParamsFile f;
  try {
    f = read_params_file(file);
  } catch (const std::exception& e) {
    throw GainSetError(e.what());
  }
  ParamSet p = x500_params();
  p.merge(f.params);
  return gain_set_of(p, file.stem().string(), file.string());
}

const std::vector<std::string>& default_free_gains() {
  static const std::vector<std::string> names = {
      "MC_ROLLRATE_P",  "MC_ROLLRATE_I",  "MC_ROLLRATE_D",    "MC_PITCHRATE_P",   "MC_PITCHRATE_I",
      "MC_PITCHRATE_D", "MC_YAWRATE_P",   "MC_YAWRATE_I",     "MC_ROLL_P",        "MC_PITCH_P",
      "MC_YAW_P",       "MPC_XY_VEL_P_ACC", "MPC_XY_VEL_I_ACC", "MPC_XY_VEL_D_ACC", "MPC_Z_VEL_P_ACC",
      "MPC_Z_VEL_I_ACC", "MPC_Z_VEL_D_ACC", "MPC_XY_P",         "MPC_Z_P"};
  return names;
}

GainRange default_range(const ParamInfo& info, double base, double factor) {
  GainRange r;
  r.px4_min = info.min.has_value();
  r.px4_max = info.max.has_value();
  r.lower = info.min.value_or(0.0);
  r.upper = info.max ? *info.max : std::max(base * factor, base > 0.0 ? 0.0 : 1.0);
  if (!(r.upper > r.lower)) r.upper = r.lower + 1.0;
  return r;
}

std::optional<std::string> check_bounds(const ParamInfo& info, double lower, double upper) {
  if (info.type != ParamType::Real32)
    return info.name + " is an integer parameter (a setting, not a gain): it cannot be tuned";
  if (info.min && lower < *info.min)
    return "lower bound " + format_number(lower) + " is below PX4's minimum of " + info.name + ", " +
           format_number(*info.min);
  if (info.max && upper > *info.max)
    return "upper bound " + format_number(upper) + " is above PX4's maximum of " + info.name + ", " +
           format_number(*info.max);
  return std::nullopt;
}

}  // namespace quadtune::px4
