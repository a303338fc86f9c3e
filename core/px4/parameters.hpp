#pragma once
// PX4 v1.16.2's parameters that the px4 controller reads (docs/px4.md#parameters): each one's
// MAVLink type, PX4 default, ground-station range and unit, and the value PX4's Gazebo x500
// boots with where it differs. A ParamSet is a set of values by name on top of those defaults,
// as a vehicle holds them: float parameters rounded to float32, int ones to the nearest integer.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace quadtune::px4 {

/// The MAVLink type code of a QGroundControl .params row (its last column).
enum class ParamType : int { Int32 = 6, Real32 = 9 };

struct ParamInfo {
  std::string name;               ///< "MC_ROLLRATE_P", "CA_ROTOR2_PX", "SIM_GZ_EC_MIN3"
  ParamType type = ParamType::Real32;
  double default_value = 0.0;     ///< PX4 v1.16.2's default
  std::optional<double> min, max; ///< PX4's @min / @max (ground-station metadata)
  std::string unit;               ///< "" when PX4 gives none
  int decimals = -1;              ///< -1: none given
  std::optional<double> increment;
  std::string file;               ///< PX4 source file of the definition
  std::optional<double> x500;     ///< the Gazebo x500's boot value where it differs from the default
};

/// Every parameter of docs/px4.md#parameters, indexed ones expanded (CA_ROTOR0..11_*,
/// CA_R0..11_SLEW, SIM_GZ_EC_MIN1..8 / MAX1..8), sorted by name.
[[nodiscard]] const std::vector<ParamInfo>& parameter_table();
/// nullptr for a name PX4's cascade here does not read.
[[nodiscard]] const ParamInfo* find_parameter(std::string_view name);

/// `value` as the vehicle stores it: the double of the nearest float32, or the nearest integer
/// (halves away from zero). Throws std::invalid_argument, naming the parameter, for a value
/// that is not finite or does not fit the type (float32, int32).
[[nodiscard]] double rounded_value(const ParamInfo& info, double value);

/// The shortest text that reads back (through a double, as PX4's `param set` and QGroundControl
/// read it) to the same stored value: "0.15", "1e-12", "-1", "800".
[[nodiscard]] std::string param_value_text(ParamType type, double value);

class ParamSet {
 public:
  /// Sets a known parameter, rounded to its type (rounded_value). Throws std::invalid_argument
  /// for an unknown name or a value rounded_value refuses.
  void set(std::string_view name, double value);
  void erase(std::string_view name);
  [[nodiscard]] bool has(std::string_view name) const;
  /// The set value or PX4's default; throws std::invalid_argument for an unknown name.
  [[nodiscard]] double value(std::string_view name) const;
  [[nodiscard]] float real(std::string_view name) const { return static_cast<float>(value(name)); }
  [[nodiscard]] std::int32_t integer(std::string_view name) const {
    return static_cast<std::int32_t>(value(name));
  }
  /// What was set explicitly, by name (sorted).
  [[nodiscard]] const std::map<std::string, double, std::less<>>& values() const { return values_; }
  /// Every value of `other` set on top of this one.
  void merge(const ParamSet& other);

 private:
  std::map<std::string, double, std::less<>> values_;
};

/// The parameters PX4's Gazebo x500 boots with that differ from the defaults (section 2's
/// x500 column: MPC_THR_HOVER, IMU_GYRO_RATEMAX, IMU_INTEG_RATE, CA_ROTOR_COUNT, CA_ROTOR0..3_*,
/// SIM_GZ_EC_MIN1..4), set explicitly.
[[nodiscard]] ParamSet x500_params();

/// Empty when every feature the set enables is modelled; otherwise the first refusal, naming the
/// parameter, its value and the rule (section 2, "Not supported"), e.g.
/// "MC_AIRMODE = 1: air-mode is not simulated; set it to 0".
[[nodiscard]] std::optional<std::string> unsupported_setting(const ParamSet& params);

}  // namespace quadtune::px4
