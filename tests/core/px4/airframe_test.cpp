#include "core/px4/airframe.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "core/schema.hpp"

namespace quadtune::px4 {
namespace {

std::string message(const Airframe& a) { return a.validate().value_or("valid"); }

TEST(Airframe, DefaultsAreTheX500AndValid) {
  const Airframe a;
  EXPECT_EQ(a.validate(), std::nullopt);
  EXPECT_DOUBLE_EQ(a.mass, 2.0 + 4 * 0.016076923076923075);
  EXPECT_EQ(a.rotors[0].spin, 1);
  EXPECT_EQ(a.rotors[2].spin, -1);
}

TEST(Airframe, HoverSpeedIsTheSpecificationsTrim) {
  // Section 8: Omega_h = sqrt(m g / (4 k_T)) = 769.432573 rad/s.
  EXPECT_NEAR(hover_rotor_speed(Airframe{}), 769.432573, 5e-7);
  EXPECT_NEAR(arm_length(Airframe{}), 0.174 * std::sqrt(2.0), 1e-15);
}

TEST(Airframe, EachScalarOutOfRangeNamesItsKeyAndValue) {
  Airframe a;
  a.mass = -1;
  EXPECT_EQ(message(a), "airframe.mass = -1: must be finite and > 0");
  a = {};
  a.Izz = 0;
  EXPECT_EQ(message(a), "airframe.Izz = 0: must be finite and > 0");
  a = {};
  a.k_T = std::nan("");
  EXPECT_EQ(message(a), "airframe.k_T = nan: must be finite and > 0");
  a = {};
  a.tau_down = 0;
  EXPECT_EQ(message(a), "airframe.tau_down = 0: must be finite and > 0");
  a = {};
  a.c_d = -1e-5;
  EXPECT_EQ(message(a), "airframe.c_d = -1e-05: must be finite and >= 0");
  a = {};
  a.R_a = -0.1;
  EXPECT_EQ(message(a), "airframe.R_a = -0.1: must be finite and >= 0");
  a = {};
  a.K_t = 0;
  EXPECT_EQ(message(a), "airframe.K_t = 0: must be finite and > 0");
  a = {};
  a.esc_min = -1;
  EXPECT_EQ(message(a), "airframe.esc_min = -1: must be finite and >= 0");
}

TEST(Airframe, ZeroDragAndResistanceAreValid) {
  Airframe a;
  a.c_d = 0;
  a.c_r = 0;
  a.R_a = 0;
  a.esc_min = 0;
  EXPECT_EQ(a.validate(), std::nullopt);
}

TEST(Airframe, EscMaxMustExceedEscMin) {
  Airframe a;
  a.esc_max = 150;
  EXPECT_EQ(message(a),
            "airframe.esc_max = 150: must be > esc_min = 150 (command 1 must spin the rotor "
            "faster than command 0)");
}

TEST(Airframe, RotorSpinMustBeOneOrMinusOne) {
  Airframe a;
  a.rotors[1].spin = 0;
  EXPECT_EQ(message(a),
            "airframe.rotors[1].spin = 0: must be 1 (counter-clockwise seen from above) or -1 "
            "(clockwise)");
}

TEST(Airframe, RotorAtTheCgIsRefused) {
  Airframe a;
  a.rotors[2].position = {0.0005, 0.0, -0.05};
  EXPECT_EQ(message(a),
            "airframe.rotors[2].position = [5e-04, 0, -0.05]: must be at least 0.001 m from the "
            "CG in x-y (a hub at the CG gives no roll or pitch torque)");
  a.rotors[2].position = {0.001, 0.0, -0.05};
  EXPECT_EQ(message(a).find("rotors[2]"), std::string::npos);  // 1 mm itself passes
}

TEST(Airframe, RotorPositionMustBeFinite) {
  Airframe a;
  a.rotors[3].position.z() = INFINITY;
  EXPECT_EQ(message(a), "airframe.rotors[3].position = [-0.174, 0.174, inf]: must be finite");
}

TEST(Airframe, FourRotorsMustLiftTheMass) {
  Airframe a;
  a.mass = 20;  // 4 k_T 1000^2 = 34.19 N < 196 N
  EXPECT_EQ(message(a),
            "airframe.omega_max = 1000: the four rotors at full speed (1000 rad/s) give "
            "34.19432 N, not more than the weight 196.13299999999998 N; raise k_T or the top speed, or "
            "lower mass");
  a = {};
  a.esc_max = 500;  // the ESC's top speed is the slower limit
  EXPECT_EQ(message(a),
            "airframe.esc_max = 500: the four rotors at full speed (500 rad/s) give 8.54858 N, "
            "not more than the weight 20.24394303076923 N; raise k_T or the top speed, or lower "
            "mass");
}

TEST(Airframe, SameSpinOnOneSideCannotControlYaw) {
  // Front rotors one way, rear ones the other: pitch and yaw torque are the same combination.
  Airframe a;
  a.rotors[0] = {{0.174, 0.174, 0.0}, 1};
  a.rotors[1] = {{0.174, -0.174, 0.0}, 1};
  a.rotors[2] = {{-0.174, -0.174, 0.0}, -1};
  a.rotors[3] = {{-0.174, 0.174, 0.0}, -1};
  EXPECT_EQ(message(a),
            "airframe.rotors: the four rotors cannot control roll, pitch and yaw independently: "
            "the map from the squared rotor speeds to (roll, pitch, yaw torque, thrust) is "
            "singular; place the rotors around the CG, not on one line, with spin = 1 on one "
            "diagonal and spin = -1 on the other");
}

TEST(Airframe, RotorsOnOneLineAndOneSpinAreRefused) {
  Airframe a;
  for (int i = 0; i < 4; ++i) a.rotors[static_cast<std::size_t>(i)].position = {0.1 * (i - 1.5), 0.0, 0.0};
  EXPECT_EQ(message(a).rfind("airframe.rotors: the four rotors cannot control", 0), 0u);
  a = {};
  for (Rotor& r : a.rotors) r.spin = 1;
  EXPECT_EQ(message(a).rfind("airframe.rotors: the four rotors cannot control", 0), 0u);
}

TEST(Airframe, NoMomentConstantCannotControlYaw) {
  Airframe a;
  a.k_m = 0;
  EXPECT_EQ(message(a),
            "airframe.k_m = 0: must be > 0 for the rotors to control yaw (a rotor's yaw torque is "
            "k_m times its thrust)");
}

TEST(Airframe, EffectivenessFollowsTheRotorGeometry) {
  // Rotor 0 (front right, counter-clockwise) rolls left, pitches up and yaws right.
  const Airframe a;
  const Eigen::Matrix4d B = rotor_effectiveness(a);
  EXPECT_DOUBLE_EQ(B(0, 0), -0.174 * a.k_T);
  EXPECT_DOUBLE_EQ(B(1, 0), 0.174 * a.k_T);
  EXPECT_DOUBLE_EQ(B(2, 0), a.k_m * a.k_T);
  EXPECT_DOUBLE_EQ(B(2, 2), -a.k_m * a.k_T);
  EXPECT_DOUBLE_EQ(B(3, 3), a.k_T);
}

TEST(AirframePresets, X500IsTheOnlyPresetAndMatchesTheDefaults) {
  ASSERT_EQ(airframe_presets().size(), 1u);
  EXPECT_EQ(airframe_presets()[0].name, "x500");
  EXPECT_NE(airframe_presets()[0].description.find("PX4-gazebo-models"), std::string_view::npos);
  const auto x500 = airframe_preset("X500");  // ASCII case ignored
  ASSERT_TRUE(x500.has_value());
  EXPECT_EQ(x500->mass, Airframe{}.mass);
  EXPECT_EQ(x500->rotors[3].position, Airframe{}.rotors[3].position);
  EXPECT_EQ(airframe_preset("x600"), std::nullopt);
  EXPECT_EQ(airframe_preset_names(), "\"x500\"");
}

TEST(AirframePresets, EveryPresetIsValid) {
  for (const AirframePreset& p : airframe_presets()) EXPECT_EQ(p.airframe.validate(), std::nullopt) << p.name;
}

TEST(AirframeSchema, ListsEveryKeyWithAUnit) {
  const auto& sc = airframe_schema();
  EXPECT_EQ(sc.section, "airframe");
  ASSERT_NE(sc.find("preset"), nullptr);
  EXPECT_TRUE(sc.find("preset")->required);
  ASSERT_NE(sc.find("rotors"), nullptr);
  for (const char* k : {"mass", "Ixx", "Iyy", "Izz", "k_T", "k_m", "omega_max", "tau_up", "tau_down",
                        "esc_min", "esc_max", "c_d", "c_r", "K_t", "R_a"}) {
    const auto* f = sc.find(k);
    ASSERT_NE(f, nullptr) << k;
    EXPECT_FALSE(f->unit.empty()) << k;
    EXPECT_FALSE(f->doc.empty()) << k;
  }
  EXPECT_NE(schema::markdown_table(sc, Airframe{}).find("| `k_T` | number | `8.54858e-06` |"),
            std::string::npos);
}

TEST(AirframeSchema, DocsShowTheGeneratedKeyTables) {
  // docs/px4.md#airframes lists the keys from the schemas, so the page cannot drift from the
  // reader. On failure, paste the tables printed here.
  std::ifstream in(std::string(QUADTUNE_SOURCE_DIR) + "/docs/px4.md");
  ASSERT_TRUE(in) << "docs/px4.md";
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string airframe = schema::markdown_table(airframe_schema(), Airframe{});
  const std::string rotor = schema::markdown_table(rotor_schema(), Rotor{});
  EXPECT_NE(ss.str().find(airframe), std::string::npos) << airframe;
  EXPECT_NE(ss.str().find(rotor), std::string::npos) << rotor;
}

}  // namespace
}  // namespace quadtune::px4
