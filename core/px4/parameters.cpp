#include "core/px4/parameters.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/format.hpp"

namespace quadtune::px4 {
namespace {

// Paths inside PX4-Autopilot v1.16.2 (docs/px4.md#parameters).
constexpr const char* kRateFile = "src/modules/mc_rate_control/mc_rate_control_params.c";
constexpr const char* kAttFile = "src/modules/mc_att_control/mc_att_control_params.c";
constexpr const char* kGainFile = "src/modules/mc_pos_control/multicopter_position_control_gain_params.c";
constexpr const char* kLimitsFile = "src/modules/mc_pos_control/multicopter_position_control_limits_params.c";
constexpr const char* kPosFile = "src/modules/mc_pos_control/multicopter_position_control_params.c";
constexpr const char* kRespFile = "src/modules/mc_pos_control/multicopter_responsiveness_params.c";
constexpr const char* kGyroFile = "src/modules/sensors/vehicle_angular_velocity/imu_gyro_parameters.c";
constexpr const char* kImuFile = "src/modules/sensors/vehicle_imu/imu_parameters.c";
constexpr const char* kEkfFile = "src/modules/ekf2/module.yaml";
constexpr const char* kAllocFile = "src/modules/control_allocator/module.yaml";
constexpr const char* kMixerFile = "src/lib/mixer_module/params.c";
constexpr const char* kMotorFile = "src/lib/mixer_module/motor_params.c";
constexpr const char* kGzFile = "src/modules/simulation/gz_bridge/module.yaml";

constexpr int kMaxRotors = 12;     // CA_ROTOR0..11, CA_R0..11_SLEW, bits of CA_R_REV
constexpr int kMaxGzOutputs = 8;   // SIM_GZ_EC_MIN1..8 / MAX1..8, bits of SIM_GZ_EC_REV

using Opt = std::optional<double>;
constexpr std::nullopt_t none = std::nullopt;

ParamInfo real(std::string name, double def, Opt min, Opt max, std::string unit, int decimals, Opt increment,
               const char* file, Opt x500 = none) {
  ParamInfo p;
  p.name = std::move(name);
  p.type = ParamType::Real32;
  p.default_value = def;
  p.min = min;
  p.max = max;
  p.unit = std::move(unit);
  p.decimals = decimals;
  p.increment = increment;
  p.file = file;
  p.x500 = x500;
  return p;
}

ParamInfo integer(std::string name, double def, Opt min, Opt max, std::string unit, const char* file,
                  Opt x500 = none) {
  ParamInfo p;
  p.name = std::move(name);
  p.type = ParamType::Int32;
  p.default_value = def;
  p.min = min;
  p.max = max;
  p.unit = std::move(unit);
  p.file = file;
  p.x500 = x500;
  return p;
}

std::vector<ParamInfo> build_table() {
  std::vector<ParamInfo> t;
  const auto add = [&t](ParamInfo p) { t.push_back(std::move(p)); };

  add(real("MC_ROLLRATE_P", 0.15, 0.01, 0.5, "", 3, 0.01, kRateFile));
  add(real("MC_ROLLRATE_I", 0.2, 0.0, none, "", 3, 0.01, kRateFile));
  add(real("MC_ROLLRATE_D", 0.003, 0.0, 0.01, "", 4, 0.0005, kRateFile));
  add(real("MC_ROLLRATE_FF", 0.0, 0.0, none, "", 4, none, kRateFile));
  add(real("MC_ROLLRATE_K", 1.0, 0.01, 5.0, "", 4, 0.0005, kRateFile));
  add(real("MC_PITCHRATE_P", 0.15, 0.01, 0.6, "", 3, 0.01, kRateFile));
  add(real("MC_PITCHRATE_I", 0.2, 0.0, none, "", 3, 0.01, kRateFile));
  add(real("MC_PITCHRATE_D", 0.003, 0.0, none, "", 4, 0.0005, kRateFile));  // PX4 gives no @max here
  add(real("MC_PITCHRATE_FF", 0.0, 0.0, none, "", 4, none, kRateFile));
  add(real("MC_PITCHRATE_K", 1.0, 0.01, 5.0, "", 4, 0.0005, kRateFile));
  add(real("MC_YAWRATE_P", 0.2, 0.0, 0.6, "", 2, 0.01, kRateFile));
  add(real("MC_YAWRATE_I", 0.1, 0.0, none, "", 2, 0.01, kRateFile));
  add(real("MC_YAWRATE_D", 0.0, 0.0, none, "", 2, 0.01, kRateFile));
  add(real("MC_YAWRATE_FF", 0.0, 0.0, none, "", 4, 0.01, kRateFile));
  add(real("MC_YAWRATE_K", 1.0, 0.0, 5.0, "", 4, 0.0005, kRateFile));
  for (const char* n : {"MC_RR_INT_LIM", "MC_PR_INT_LIM", "MC_YR_INT_LIM"})
    add(real(n, 0.3, 0.0, none, "", 2, 0.01, kRateFile));
  add(real("MC_YAW_TQ_CUTOFF", 2.0, 0.0, 10.0, "Hz", 3, none, kRateFile));
  add(integer("MC_BAT_SCALE_EN", 0, none, none, "", kRateFile));  // boolean

  add(real("MC_ROLL_P", 6.5, 0.0, 12.0, "", 2, 0.1, kAttFile));
  add(real("MC_PITCH_P", 6.5, 0.0, 12.0, "", 2, 0.1, kAttFile));
  add(real("MC_YAW_P", 2.8, 0.0, 5.0, "", 2, 0.1, kAttFile));
  add(real("MC_YAW_WEIGHT", 0.4, 0.0, 1.0, "", 2, 0.1, kAttFile));
  add(real("MC_ROLLRATE_MAX", 220.0, 0.0, 1800.0, "deg/s", 1, 5.0, kAttFile));
  add(real("MC_PITCHRATE_MAX", 220.0, 0.0, 1800.0, "deg/s", 1, 5.0, kAttFile));
  add(real("MC_YAWRATE_MAX", 200.0, 0.0, 1800.0, "deg/s", 1, 5.0, kAttFile));

  add(real("MPC_XY_P", 0.95, 0.0, 2.0, "", 2, 0.1, kGainFile));
  add(real("MPC_Z_P", 1.0, 0.1, 1.5, "", 2, 0.1, kGainFile));
  add(real("MPC_XY_VEL_P_ACC", 1.8, 1.2, 5.0, "", 2, 0.1, kGainFile));
  add(real("MPC_XY_VEL_I_ACC", 0.4, 0.0, 60.0, "", 2, 0.02, kGainFile));
  add(real("MPC_XY_VEL_D_ACC", 0.2, 0.1, 2.0, "", 2, 0.02, kGainFile));
  add(real("MPC_Z_VEL_P_ACC", 4.0, 2.0, 15.0, "", 2, 0.1, kGainFile));
  add(real("MPC_Z_VEL_I_ACC", 2.0, 0.2, 3.0, "", 2, 0.1, kGainFile));
  add(real("MPC_Z_VEL_D_ACC", 0.0, 0.0, 2.0, "", 2, 0.02, kGainFile));

  add(real("MPC_XY_VEL_MAX", 12.0, 0.0, 20.0, "m/s", 1, 1.0, kLimitsFile));
  add(real("MPC_Z_VEL_MAX_UP", 3.0, 0.5, 8.0, "m/s", 1, 0.1, kLimitsFile));
  add(real("MPC_Z_VEL_MAX_DN", 1.5, 0.5, 4.0, "m/s", 1, 0.1, kLimitsFile));
  add(real("MPC_TILTMAX_AIR", 45.0, 20.0, 89.0, "deg", 0, 1.0, kLimitsFile));
  // Not read by the cascade in flight, but x500-default.params lists it (the takeoff ramp's
  // tilt limit) and its reference runs count no unknown name, so it is known here.
  add(real("MPC_TILTMAX_LND", 12.0, 5.0, 89.0, "deg", 0, 1.0, kLimitsFile));
  add(real("MPC_THR_MIN", 0.12, 0.05, 0.5, "norm", 2, 0.01, kLimitsFile));
  add(real("MPC_THR_MAX", 1.0, 0.0, 1.0, "norm", 2, 0.05, kLimitsFile));
  add(integer("MPC_ACC_DECOUPLE", 1, none, none, "", kLimitsFile));  // boolean

  add(real("MPC_THR_HOVER", 0.5, 0.1, 0.8, "norm", 2, 0.01, kPosFile, 0.6));
  add(integer("MPC_USE_HTE", 1, none, none, "", kPosFile));  // boolean
  add(real("MPC_THR_XY_MARG", 0.3, 0.0, 0.5, "norm", 2, 0.01, kPosFile));
  add(real("MPC_VEL_LP", 0.0, 0.0, 50.0, "Hz", 1, 0.5, kPosFile));
  add(real("MPC_VELD_LP", 5.0, 0.0, 50.0, "Hz", 1, 0.5, kPosFile));
  add(real("MPC_VEL_NF_FRQ", 0.0, 0.0, 50.0, "Hz", 1, 0.5, kPosFile));
  add(real("MPC_VEL_NF_BW", 5.0, 0.0, 50.0, "Hz", 1, 0.5, kPosFile));

  add(real("SYS_VEHICLE_RESP", -0.4, -1.0, 1.0, "", 2, 0.05, kRespFile));
  add(real("MPC_XY_VEL_ALL", -10.0, -20.0, 20.0, "", 1, 1.0, kRespFile));
  add(real("MPC_Z_VEL_ALL", -3.0, -3.0, 8.0, "", 1, 0.5, kRespFile));

  add(real("IMU_GYRO_CUTOFF", 40.0, 0.0, 1000.0, "Hz", 1, 0.1, kGyroFile));
  add(real("IMU_DGYRO_CUTOFF", 30.0, 0.0, 1000.0, "Hz", 1, 0.1, kGyroFile));
  add(integer("IMU_GYRO_RATEMAX", 400, 100.0, 2000.0, "Hz", kGyroFile, 800.0));
  for (const char* k : {"0", "1"}) {
    add(real(std::string("IMU_GYRO_NF") + k + "_FRQ", 0.0, 0.0, 1000.0, "Hz", 1, 0.1, kGyroFile));
    add(real(std::string("IMU_GYRO_NF") + k + "_BW", 20.0, 0.0, 100.0, "Hz", 1, 0.1, kGyroFile));
  }
  add(integer("IMU_GYRO_DNF_EN", 0, 0.0, 3.0, "", kGyroFile));  // bitmask: 0 ESC RPM, 1 FFT
  add(integer("IMU_INTEG_RATE", 200, 100.0, 1000.0, "Hz", kImuFile, 250.0));
  add(integer("EKF2_PREDICT_US", 10000, 1000.0, 20000.0, "us", kEkfFile));

  add(integer("CA_AIRFRAME", 0, none, none, "", kAllocFile));     // enum 0..15, 0 multirotor
  add(integer("CA_METHOD", 2, none, none, "", kAllocFile));       // enum 0..2, 2 automatic
  add(integer("CA_R_REV", 0, 0.0, 4095.0, "", kAllocFile));       // bitmask, bit i: motor i+1
  add(integer("CA_ROTOR_COUNT", 0, none, none, "", kAllocFile, 4.0));  // enum 0..12
  // The x500's four rotors (4001_gz_x500); CA_ROTOR4..11 keep PX4's defaults.
  constexpr std::array<double, 4> px{0.13, -0.13, 0.13, -0.13};
  constexpr std::array<double, 4> py{0.22, -0.20, -0.22, 0.20};
  constexpr std::array<double, 4> km{0.05, 0.05, -0.05, -0.05};
  for (int i = 0; i < kMaxRotors; ++i) {
    const std::string r = "CA_ROTOR" + std::to_string(i) + "_";
    const bool x500 = i < 4;
    add(real(r + "PX", 0.0, -100.0, 100.0, "m", 2, 0.1, kAllocFile, x500 ? Opt(px[i]) : none));
    add(real(r + "PY", 0.0, -100.0, 100.0, "m", 2, 0.1, kAllocFile, x500 ? Opt(py[i]) : none));
    add(real(r + "PZ", 0.0, -100.0, 100.0, "m", 2, 0.1, kAllocFile));
    add(real(r + "AX", 0.0, -100.0, 100.0, "", 2, 0.1, kAllocFile));
    add(real(r + "AY", 0.0, -100.0, 100.0, "", 2, 0.1, kAllocFile));
    add(real(r + "AZ", -1.0, -100.0, 100.0, "", 2, 0.1, kAllocFile));
    add(real(r + "CT", 6.5, 0.0, 100.0, "", 1, 1.0, kAllocFile));
    add(real(r + "KM", 0.05, -1.0, 1.0, "", 3, 0.01, kAllocFile, x500 ? Opt(km[i]) : none));
    add(real("CA_R" + std::to_string(i) + "_SLEW", 0.0, 0.0, 10.0, "s", 2, 0.01, kAllocFile));
  }

  add(integer("MC_AIRMODE", 0, none, none, "", kMixerFile));  // enum 0 off, 1 roll/pitch, 2 +yaw
  add(real("THR_MDL_FAC", 0.0, 0.0, 1.0, "", 1, 0.1, kMotorFile));

  for (int i = 1; i <= kMaxGzOutputs; ++i) {
    const std::string n = std::to_string(i);
    add(integer("SIM_GZ_EC_MIN" + n, 0, 0.0, 1000.0, "", kGzFile, i <= 4 ? Opt(150.0) : none));
    add(integer("SIM_GZ_EC_MAX" + n, 1000, 0.0, 1000.0, "", kGzFile));
  }
  add(integer("SIM_GZ_EC_REV", 0, 0.0, 255.0, "", kGzFile));  // bitmask, bit i: output i+1

  // What PX4 holds is the float32 (or integer) of each literal.
  for (ParamInfo& p : t) {
    p.default_value = rounded_value(p, p.default_value);
    if (p.x500) p.x500 = rounded_value(p, *p.x500);
  }
  std::sort(t.begin(), t.end(), [](const ParamInfo& a, const ParamInfo& b) { return a.name < b.name; });
  return t;
}

const ParamInfo& known(std::string_view name) {
  const ParamInfo* info = find_parameter(name);
  if (info == nullptr)
    throw std::invalid_argument(std::string(name) +
                                " is not a PX4 parameter that quadtune reads (px4/parameters.hpp); "
                                "expected a name such as MC_ROLLRATE_P");
  return *info;
}

}  // namespace

double rounded_value(const ParamInfo& info, double value) {
  if (!std::isfinite(value))
    throw std::invalid_argument(info.name + " = " + format_number(value) +
                                ": not a finite number; give a finite value");
  if (info.type == ParamType::Real32) {
    const float f = static_cast<float>(value);
    if (!std::isfinite(f))
      throw std::invalid_argument(info.name + " = " + format_number(value) +
                                  ": outside float32's range; give a value within +-3.4028235e38");
    return static_cast<double>(f);
  }
  const double r = std::round(value);
  if (r < static_cast<double>(std::numeric_limits<std::int32_t>::min()) ||
      r > static_cast<double>(std::numeric_limits<std::int32_t>::max()))
    throw std::invalid_argument(info.name + " = " + format_number(value) +
                                ": outside int32's range; give an integer within -2147483648..2147483647");
  return r == 0.0 ? 0.0 : r;  // no "-0" for an integer parameter
}

std::string param_value_text(ParamType type, double value) {
  std::array<char, 64> buf{};
  if (type == ParamType::Int32) {
    const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), static_cast<long long>(value));
    return std::string(buf.data(), res.ptr);
  }
  const float f = static_cast<float>(value);
  auto res = std::to_chars(buf.data(), buf.data() + buf.size(), f);
  // The shortest float32 text is read back through a double by PX4 and QGroundControl; should
  // that double round to a neighbouring float32, nine significant digits always suffice.
  double back = 0.0;
  std::from_chars(buf.data(), res.ptr, back);
  if (static_cast<float>(back) != f)
    res = std::to_chars(buf.data(), buf.data() + buf.size(), static_cast<double>(f), std::chars_format::general, 9);
  return std::string(buf.data(), res.ptr);
}

const std::vector<ParamInfo>& parameter_table() {
  static const std::vector<ParamInfo> table = build_table();
  return table;
}

const ParamInfo* find_parameter(std::string_view name) {
  const auto& t = parameter_table();
  const auto it = std::lower_bound(t.begin(), t.end(), name,
                                   [](const ParamInfo& p, std::string_view n) { return p.name < n; });
  return it != t.end() && it->name == name ? &*it : nullptr;
}

void ParamSet::set(std::string_view name, double value) {
  const ParamInfo& info = known(name);
  values_[info.name] = rounded_value(info, value);
}

void ParamSet::erase(std::string_view name) {
  if (const auto it = values_.find(name); it != values_.end()) values_.erase(it);
}

bool ParamSet::has(std::string_view name) const { return values_.find(name) != values_.end(); }

double ParamSet::value(std::string_view name) const {
  const ParamInfo& info = known(name);
  const auto it = values_.find(name);
  return it != values_.end() ? it->second : info.default_value;
}

void ParamSet::merge(const ParamSet& other) {
  for (const auto& [name, v] : other.values_) values_[name] = v;
}

ParamSet x500_params() {
  ParamSet s;
  for (const ParamInfo& p : parameter_table())
    if (p.x500) s.set(p.name, *p.x500);
  return s;
}

namespace {

std::string setting(const ParamSet& params, const std::string& name) {
  return name + " = " + param_value_text(known(name).type, params.value(name));
}

// The lowest bit of `mask` below bit `count` that is set.
std::optional<int> first_bit_below(std::int32_t mask, int count) {
  for (int b = 0; b < count && b < 31; ++b)
    if ((mask >> b) & 1) return b;
  return std::nullopt;
}

}  // namespace

std::optional<std::string> unsupported_setting(const ParamSet& params) {
  // Enabling conditions are PX4's own (docs/px4.md#what-is-simulated-and-what-is-not): a feature
  // that is switched off by any of its parameters is accepted whatever the others say.
  for (const char* k : {"0", "1"}) {
    const std::string frq = std::string("IMU_GYRO_NF") + k + "_FRQ";
    const std::string bw = std::string("IMU_GYRO_NF") + k + "_BW";
    if (params.real(frq) > 0.0f && params.real(bw) > 0.0f)
      return setting(params, frq) + ": the static gyro notch filter " + k + " (on, with " + setting(params, bw) +
             ") is not modelled; set " + frq + " or " + bw + " to 0";
  }
  if (params.integer("IMU_GYRO_DNF_EN") & 0b11)
    return setting(params, "IMU_GYRO_DNF_EN") +
           ": the dynamic gyro notch filters (bit 0 ESC RPM, bit 1 FFT) are not modelled; clear bits 0 and 1";
  if (params.real("MPC_VEL_NF_FRQ") > 0.0f && params.real("MPC_VEL_NF_BW") > 0.0f)
    return setting(params, "MPC_VEL_NF_FRQ") + ": the velocity notch filter (on, with " +
           setting(params, "MPC_VEL_NF_BW") + ") is not modelled; set MPC_VEL_NF_FRQ or MPC_VEL_NF_BW to 0";
  if (params.integer("MC_BAT_SCALE_EN") != 0)
    return setting(params, "MC_BAT_SCALE_EN") + ": battery scaling of the rate controller is not modelled; set it to 0";
  if (const std::int32_t m = params.integer("MC_AIRMODE"); m == 1 || m == 2)
    return setting(params, "MC_AIRMODE") + ": air-mode is not simulated; set it to 0";

  // Per-motor settings count for the motors PX4 allocates to, 1..CA_ROTOR_COUNT.
  const int rotors = std::clamp<int>(params.integer("CA_ROTOR_COUNT"), 0, kMaxRotors);
  if (const auto b = first_bit_below(params.integer("CA_R_REV"), rotors))
    return setting(params, "CA_R_REV") + ": reversible motors are not modelled (bit " + std::to_string(*b) +
           ", motor " + std::to_string(*b + 1) + "); clear bits 0.." + std::to_string(rotors - 1);
  if (params.integer("CA_AIRFRAME") != 0)
    return setting(params, "CA_AIRFRAME") + ": only the multirotor airframe is modelled; set it to 0";
  if (params.integer("CA_ROTOR_COUNT") != 4)
    return setting(params, "CA_ROTOR_COUNT") + ": only a quadrotor is modelled; set it to 4";
  if (const std::int32_t m = params.integer("CA_METHOD"); m < 0 || m > 2)
    return setting(params, "CA_METHOD") +
           ": only the pseudo-inverse allocators are modelled; set it to 0, 1 or 2 (2: automatic)";

  const int outputs = std::min(rotors, kMaxGzOutputs);
  if (const auto b = first_bit_below(params.integer("SIM_GZ_EC_REV"), outputs))
    return setting(params, "SIM_GZ_EC_REV") + ": a reversed motor output range is not modelled (bit " +
           std::to_string(*b) + ", motor " + std::to_string(*b + 1) + "); clear bits 0.." +
           std::to_string(outputs - 1);
  // A MIN above its MAX is swapped (as PX4's MixingOutput does), so ranges compare ordered.
  const auto range = [&params](int i) {
    const std::int32_t lo = params.integer("SIM_GZ_EC_MIN" + std::to_string(i));
    const std::int32_t hi = params.integer("SIM_GZ_EC_MAX" + std::to_string(i));
    return std::pair{std::min(lo, hi), std::max(lo, hi)};
  };
  for (int i = 1; i <= outputs; ++i) {
    const std::string n = std::to_string(i);
    const std::string min = "SIM_GZ_EC_MIN" + n;
    const std::string max = "SIM_GZ_EC_MAX" + n;
    if (params.integer(min) == params.integer(max))
      return setting(params, min) + ": an empty motor output range (" + setting(params, max) +
             ") is not modelled; make " + min + " and " + max + " differ";
    if (i > 1 && range(i) != range(1)) {
      const auto [lo1, hi1] = range(1);
      const auto [lo, hi] = range(i);
      const std::string differing = params.integer(min) != params.integer("SIM_GZ_EC_MIN1") ? min : max;
      return setting(params, differing) + ": motor outputs with different ranges are not modelled (motor 1 " +
             std::to_string(lo1) + ".." + std::to_string(hi1) + ", motor " + n + " " + std::to_string(lo) + ".." +
             std::to_string(hi) + "); give SIM_GZ_EC_MIN" + n + " and SIM_GZ_EC_MAX" + n + " motor 1's values";
    }
  }
  return std::nullopt;
}

}  // namespace quadtune::px4
