#include "core/px4/parameters.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <gtest/gtest.h>

namespace quadtune::px4 {
namespace {

// The reference file's rows, read here without px4/params_file so that this test checks the
// table against the file on its own: name -> (value text, type).
std::vector<std::pair<std::string, std::pair<std::string, int>>> reference_rows() {
  std::ifstream in(std::string(QUADTUNE_SOURCE_DIR) + "/data/px4/x500-default.params");
  EXPECT_TRUE(in) << "data/px4/x500-default.params is missing";
  std::vector<std::pair<std::string, std::pair<std::string, int>>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream f(line);
    std::string sysid, compid, name, value;
    int type = 0;
    f >> sysid >> compid >> name >> value >> type;
    rows.push_back({name, {value, type}});
  }
  return rows;
}

TEST(Px4ParameterTable, IsSortedAndUniqueByName) {
  const auto& t = parameter_table();
  EXPECT_TRUE(std::is_sorted(t.begin(), t.end(), [](const auto& a, const auto& b) { return a.name < b.name; }));
  EXPECT_EQ(std::adjacent_find(t.begin(), t.end(), [](const auto& a, const auto& b) { return a.name == b.name; }),
            t.end());
  // 70 single parameters + CA_ROTOR0..11 x 8 + CA_R0..11_SLEW + SIM_GZ_EC_MIN/MAX1..8.
  EXPECT_EQ(t.size(), 70u + 96u + 12u + 16u);
}

TEST(Px4ParameterTable, HoldsEveryNameOfTheReferenceFileWithItsType) {
  const auto rows = reference_rows();
  ASSERT_EQ(rows.size(), 194u);
  for (const auto& [name, vt] : rows) {
    const ParamInfo* info = find_parameter(name);
    ASSERT_NE(info, nullptr) << name;
    EXPECT_EQ(static_cast<int>(info->type), vt.second) << name;
  }
  EXPECT_EQ(rows.size(), parameter_table().size());  // and nothing else
}

TEST(Px4ParameterTable, X500OverTheDefaultsGivesTheReferenceFileExactly) {
  const ParamSet x500 = x500_params();
  for (const auto& [name, vt] : reference_rows()) {
    const double expected = vt.second == 9 ? static_cast<double>(std::stof(vt.first)) : std::stod(vt.first);
    EXPECT_EQ(x500.value(name), expected) << name;
  }
}

TEST(Px4ParameterTable, X500SetsOnlyItsColumnExplicitly) {
  const ParamSet x500 = x500_params();
  // MPC_THR_HOVER, IMU_GYRO_RATEMAX, IMU_INTEG_RATE, CA_ROTOR_COUNT, CA_ROTOR0..3_PX/PY/KM,
  // SIM_GZ_EC_MIN1..4.
  EXPECT_EQ(x500.values().size(), 4u + 12u + 4u);
  EXPECT_EQ(x500.value("MPC_THR_HOVER"), static_cast<double>(0.6f));
  EXPECT_EQ(x500.integer("IMU_GYRO_RATEMAX"), 800);
  EXPECT_EQ(x500.integer("SIM_GZ_EC_MIN4"), 150);
  EXPECT_FALSE(x500.has("SIM_GZ_EC_MIN5"));
  EXPECT_EQ(x500.real("CA_ROTOR2_KM"), -0.05f);
}

TEST(Px4ParameterTable, DefaultsAndMetadataFollowTheSpecification) {
  const ParamInfo* p = find_parameter("MC_ROLLRATE_P");
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->type, ParamType::Real32);
  EXPECT_EQ(p->default_value, static_cast<double>(0.15f));  // what PX4 holds, not 0.15
  EXPECT_EQ(p->min, 0.01);
  EXPECT_EQ(p->max, 0.5);
  EXPECT_EQ(p->decimals, 3);
  EXPECT_EQ(p->increment, 0.01);
  EXPECT_EQ(p->file, "src/modules/mc_rate_control/mc_rate_control_params.c");
  EXPECT_FALSE(find_parameter("MC_PITCHRATE_D")->max.has_value());
  EXPECT_EQ(find_parameter("CA_ROTOR11_AZ")->default_value, -1.0);
  EXPECT_EQ(find_parameter("SIM_GZ_EC_MAX8")->type, ParamType::Int32);
  EXPECT_EQ(find_parameter("IMU_GYRO_RATEMAX")->x500, 800.0);
  EXPECT_EQ(find_parameter("MC_YAWRATE_MAX")->unit, "deg/s");
  EXPECT_EQ(find_parameter("ATC_RAT_RLL_P"), nullptr);
  EXPECT_EQ(find_parameter("CA_ROTOR12_PX"), nullptr);
}

TEST(Px4ParamSet, RoundsToTheParameterType) {
  ParamSet s;
  s.set("MC_ROLLRATE_P", 0.1);
  EXPECT_EQ(s.value("MC_ROLLRATE_P"), static_cast<double>(0.1f));
  EXPECT_EQ(s.real("MC_ROLLRATE_P"), 0.1f);
  s.set("CA_ROTOR_COUNT", 3.6);
  EXPECT_EQ(s.value("CA_ROTOR_COUNT"), 4.0);
  s.set("CA_ROTOR_COUNT", 2.5);  // halves away from zero
  EXPECT_EQ(s.integer("CA_ROTOR_COUNT"), 3);
  EXPECT_TRUE(s.has("CA_ROTOR_COUNT"));
  s.erase("CA_ROTOR_COUNT");
  EXPECT_FALSE(s.has("CA_ROTOR_COUNT"));
  EXPECT_EQ(s.integer("CA_ROTOR_COUNT"), 0);  // back to PX4's default
}

TEST(Px4ParamSet, RefusesUnknownNamesAndValuesThatDoNotFit) {
  ParamSet s;
  try {
    s.set("ATC_RAT_RLL_P", 0.1);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "ATC_RAT_RLL_P is not a PX4 parameter that quadtune reads (px4/parameters.hpp); expected a "
                 "name such as MC_ROLLRATE_P");
  }
  EXPECT_THROW((void)s.value("ATC_RAT_RLL_P"), std::invalid_argument);
  try {
    s.set("MC_ROLLRATE_P", 1e39);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "MC_ROLLRATE_P = 1e+39: outside float32's range; give a value within +-3.4028235e38");
  }
  EXPECT_THROW(s.set("CA_METHOD", 3e9), std::invalid_argument);
  EXPECT_THROW(s.set("CA_METHOD", std::nan("")), std::invalid_argument);
  EXPECT_TRUE(s.values().empty());
}

TEST(Px4ParamSet, MergeSetsTheOtherValuesOnTop) {
  ParamSet a = x500_params();
  ParamSet b;
  b.set("MPC_THR_HOVER", 0.7);
  b.set("MC_ROLL_P", 7.0);
  a.merge(b);
  EXPECT_EQ(a.real("MPC_THR_HOVER"), 0.7f);
  EXPECT_EQ(a.real("MC_ROLL_P"), 7.0f);
  EXPECT_EQ(a.integer("CA_ROTOR_COUNT"), 4);
}

TEST(Px4ParamValueText, IsTheShortestTextThatReadsBack) {
  EXPECT_EQ(param_value_text(ParamType::Real32, 0.15f), "0.15");
  EXPECT_EQ(param_value_text(ParamType::Real32, -1.0), "-1");
  EXPECT_EQ(param_value_text(ParamType::Real32, 1e-12f), "1e-12");
  EXPECT_EQ(param_value_text(ParamType::Int32, 800.0), "800");
  for (const float f : {0.1f, 0.3f, 3.4028235e38f, 1.17549435e-38f, 1e-45f, 123456.789f, -0.0500000007f}) {
    const std::string text = param_value_text(ParamType::Real32, f);
    EXPECT_EQ(static_cast<float>(std::stod(text)), f) << text;
  }
}

// --- unsupported_setting (specification section 2, "Not supported") ---

std::optional<std::string> refusal(const std::vector<std::pair<std::string, double>>& settings) {
  ParamSet s = x500_params();
  for (const auto& [name, v] : settings) s.set(name, v);
  return unsupported_setting(s);
}

TEST(Px4UnsupportedSetting, AcceptsTheX500AndRefusesPx4sBareDefaults) {
  EXPECT_EQ(unsupported_setting(x500_params()), std::nullopt);
  EXPECT_EQ(unsupported_setting(ParamSet{}), "CA_ROTOR_COUNT = 0: only a quadrotor is modelled; set it to 4");
}

TEST(Px4UnsupportedSetting, GyroNotchNeedsBothFrequencyAndBandwidth) {
  EXPECT_EQ(refusal({{"IMU_GYRO_NF0_FRQ", 50}}),
            "IMU_GYRO_NF0_FRQ = 50: the static gyro notch filter 0 (on, with IMU_GYRO_NF0_BW = 20) is not "
            "modelled; set IMU_GYRO_NF0_FRQ or IMU_GYRO_NF0_BW to 0");
  EXPECT_EQ(refusal({{"IMU_GYRO_NF0_FRQ", 50}, {"IMU_GYRO_NF0_BW", 0}}), std::nullopt);
  EXPECT_NE(refusal({{"IMU_GYRO_NF1_FRQ", 30}}), std::nullopt);
  EXPECT_EQ(refusal({{"IMU_GYRO_NF1_BW", 50}}), std::nullopt);  // frequency 0: off
}

TEST(Px4UnsupportedSetting, DynamicNotchOnlyForBitsZeroAndOne) {
  EXPECT_EQ(refusal({{"IMU_GYRO_DNF_EN", 2}}),
            "IMU_GYRO_DNF_EN = 2: the dynamic gyro notch filters (bit 0 ESC RPM, bit 1 FFT) are not modelled; "
            "clear bits 0 and 1");
  EXPECT_NE(refusal({{"IMU_GYRO_DNF_EN", 1}}), std::nullopt);
  EXPECT_EQ(refusal({{"IMU_GYRO_DNF_EN", 4}}), std::nullopt);
}

TEST(Px4UnsupportedSetting, VelocityNotchBatteryScalingAndAirMode) {
  EXPECT_EQ(refusal({{"MPC_VEL_NF_FRQ", 10}}),
            "MPC_VEL_NF_FRQ = 10: the velocity notch filter (on, with MPC_VEL_NF_BW = 5) is not modelled; set "
            "MPC_VEL_NF_FRQ or MPC_VEL_NF_BW to 0");
  EXPECT_EQ(refusal({{"MPC_VEL_NF_FRQ", 10}, {"MPC_VEL_NF_BW", 0}}), std::nullopt);
  EXPECT_EQ(refusal({{"MC_BAT_SCALE_EN", 1}}),
            "MC_BAT_SCALE_EN = 1: battery scaling of the rate controller is not modelled; set it to 0");
  EXPECT_EQ(refusal({{"MC_AIRMODE", 1}}), "MC_AIRMODE = 1: air-mode is not simulated; set it to 0");
  EXPECT_NE(refusal({{"MC_AIRMODE", 2}}), std::nullopt);
  EXPECT_EQ(refusal({{"MC_AIRMODE", 3}}), std::nullopt);  // acts as 0 in PX4's allocator
}

TEST(Px4UnsupportedSetting, AirframeAllocatorAndReversibleMotors) {
  EXPECT_EQ(refusal({{"CA_AIRFRAME", 1}}), "CA_AIRFRAME = 1: only the multirotor airframe is modelled; set it to 0");
  EXPECT_EQ(refusal({{"CA_ROTOR_COUNT", 6}}), "CA_ROTOR_COUNT = 6: only a quadrotor is modelled; set it to 4");
  EXPECT_EQ(refusal({{"CA_METHOD", 3}}),
            "CA_METHOD = 3: only the pseudo-inverse allocators are modelled; set it to 0, 1 or 2 (2: automatic)");
  EXPECT_EQ(refusal({{"CA_METHOD", 0}}), std::nullopt);
  EXPECT_EQ(refusal({{"CA_R_REV", 4}}),
            "CA_R_REV = 4: reversible motors are not modelled (bit 2, motor 3); clear bits 0..3");
  EXPECT_EQ(refusal({{"CA_R_REV", 16 + 2048}}), std::nullopt);  // motors 5 and 12 are not allocated
}

TEST(Px4UnsupportedSetting, MotorOutputRangesOfTheAllocatedMotors) {
  EXPECT_EQ(refusal({{"SIM_GZ_EC_REV", 1}}),
            "SIM_GZ_EC_REV = 1: a reversed motor output range is not modelled (bit 0, motor 1); clear bits 0..3");
  EXPECT_EQ(refusal({{"SIM_GZ_EC_REV", 16}}), std::nullopt);
  EXPECT_EQ(refusal({{"SIM_GZ_EC_MIN2", 100}}),
            "SIM_GZ_EC_MIN2 = 100: motor outputs with different ranges are not modelled (motor 1 150..1000, "
            "motor 2 100..1000); give SIM_GZ_EC_MIN2 and SIM_GZ_EC_MAX2 motor 1's values");
  EXPECT_NE(refusal({{"SIM_GZ_EC_MAX4", 900}}), std::nullopt);
  EXPECT_EQ(refusal({{"SIM_GZ_EC_MIN5", 100}, {"SIM_GZ_EC_MAX8", 5}}), std::nullopt);  // not allocated
  EXPECT_EQ(refusal({{"SIM_GZ_EC_MIN1", 1000}}),
            "SIM_GZ_EC_MIN1 = 1000: an empty motor output range (SIM_GZ_EC_MAX1 = 1000) is not modelled; make "
            "SIM_GZ_EC_MIN1 and SIM_GZ_EC_MAX1 differ");
  // A MIN above its MAX is swapped, as PX4 does: the range is the same.
  EXPECT_EQ(refusal({{"SIM_GZ_EC_MIN3", 1000}, {"SIM_GZ_EC_MAX3", 150}}), std::nullopt);
  EXPECT_EQ(refusal({{"SIM_GZ_EC_MIN1", 1000},
                     {"SIM_GZ_EC_MIN2", 1000},
                     {"SIM_GZ_EC_MIN3", 1000},
                     {"SIM_GZ_EC_MIN4", 1000},
                     {"SIM_GZ_EC_MAX1", 150},
                     {"SIM_GZ_EC_MAX2", 150},
                     {"SIM_GZ_EC_MAX3", 150},
                     {"SIM_GZ_EC_MAX4", 150}}),
            std::nullopt);
}

}  // namespace
}  // namespace quadtune::px4
