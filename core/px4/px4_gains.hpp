#pragma once
// The px4 controller's gain set (docs/px4.md#gain-sets): every PX4 parameter the cascade reads,
// named as PX4 names it, so that a tuning result, a QGroundControl .params file and the
// parameters a vehicle holds are one thing. A gain set that names only some parameters takes the
// x500's boot values (PX4's defaults where the x500 sets none) for the others.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/gain_set.hpp"
#include "core/px4/parameters.hpp"

namespace quadtune::px4 {

/// Every parameter of parameter_table(), in its (name) order: the names of a px4 gain set.
[[nodiscard]] std::vector<std::string> gain_set_names();

/// The parameter set a px4 gain set holds (its values on the x500's boot parameters); throws
/// std::invalid_argument for a name that is not a PX4 parameter the cascade reads.
[[nodiscard]] ParamSet params_of(const GainSet& g);
/// The gain set of every parameter's value in `p`.
[[nodiscard]] GainSet gain_set_of(const ParamSet& p, std::string name = {}, std::string source = {});
/// PX4's defaults with the x500's boot values: what PX4's Gazebo x500 flies before tuning.
[[nodiscard]] GainSet x500_gain_set();
/// A QGroundControl .params file as a gain set; throws GainSetError with the file's message.
[[nodiscard]] GainSet read_params_gain_set(const std::filesystem::path& file);

/// The parameters a px4 job tunes unless it lists its own: rate P, I, D of roll and pitch and
/// P, I of yaw; attitude P of the three axes; velocity P, I, D of xy and z; position P of xy
/// and z. K and FF of the rate loop and the yaw rate D stay as the base gives them.
[[nodiscard]] const std::vector<std::string>& default_free_gains();

/// A free parameter's default search range: PX4's @min/@max; where PX4 gives no maximum, the
/// base value times `factor` (and at least 1 for a zero base); where no minimum, 0.
struct GainRange {
  double lower = 0.0, upper = 1.0;
  bool px4_min = false, px4_max = false;  ///< the bound is PX4's own
};
[[nodiscard]] GainRange default_range(const ParamInfo& info, double base, double factor);

/// Empty when `lower`..`upper` lies within PX4's range of the parameter and the parameter can
/// be tuned (a float); otherwise why not.
[[nodiscard]] std::optional<std::string> check_bounds(const ParamInfo& info, double lower, double upper);

}  // namespace quadtune::px4
