#include "tuner/jobs/airframe_table.hpp"

#include <gtest/gtest.h>

namespace quadtune {
namespace {

using px4::Airframe;

/// The [airframe] table of `text` (a whole job file's text), read as the job reader does.
Airframe read(const std::string& text) {
  const toml::table root = toml::parse(text, std::string("job.toml"));
  const toml::table* t = root["airframe"].as_table();
  if (!t) throw std::logic_error("no [airframe] table");
  return read_airframe_table(*t);
}

std::string error_of(const std::string& text) {
  try {
    (void)read(text);
  } catch (const JobError& e) {
    return e.what();
  }
  return "no error";
}

TEST(AirframeTable, PresetAloneIsThePreset) {
  const Airframe a = read("[airframe]\npreset = \"x500\"\n");
  EXPECT_EQ(a.mass, Airframe{}.mass);
  EXPECT_EQ(a.k_T, Airframe{}.k_T);
  EXPECT_EQ(a.rotors[2].position, Airframe{}.rotors[2].position);
  EXPECT_EQ(read("[airframe]\npreset = \"X500\"\n").mass, Airframe{}.mass);  // case ignored
}

TEST(AirframeTable, KeysOverrideThePreset) {
  const Airframe a = read(
      "[airframe]\npreset = \"x500\"\nmass = 2.5\nomega_max = 1100\nesc_max = 1100\nc_d = 0\n");
  EXPECT_EQ(a.mass, 2.5);
  EXPECT_EQ(a.omega_max, 1100.0);  // an integer is a number
  EXPECT_EQ(a.esc_max, 1100.0);
  EXPECT_EQ(a.c_d, 0.0);
  EXPECT_EQ(a.Ixx, Airframe{}.Ixx);
}

TEST(AirframeTable, RotorsReplaceAllFour) {
  const Airframe a = read(R"([airframe]
preset = "x500"
[[airframe.rotors]]
position = [0.2, 0.2, -0.05]
spin = 1
[[airframe.rotors]]
position = [-0.2, -0.2, -0.05]
spin = 1
[[airframe.rotors]]
position = [0.2, -0.2, -0.05]
spin = -1
[[airframe.rotors]]
position = [-0.2, 0.2, -0.05]
spin = -1
)");
  EXPECT_EQ(a.rotors[0].position, Eigen::Vector3d(0.2, 0.2, -0.05));
  EXPECT_EQ(a.rotors[3].position, Eigen::Vector3d(-0.2, 0.2, -0.05));
  EXPECT_EQ(a.rotors[3].spin, -1);
}

TEST(AirframeTable, PresetIsRequired) {
  EXPECT_EQ(error_of("[airframe]\nmass = 2\n"),
            "job.toml:1:1: airframe.preset: missing; expected \"x500\", the airframe every key not "
            "written here comes from (`quadtune airframes` lists them)");
}

TEST(AirframeTable, UnknownPresetListsThePresets) {
  EXPECT_EQ(error_of("[airframe]\npreset = \"x600\"\n"),
            "job.toml:2:10: airframe.preset: \"x600\" is not a preset; expected \"x500\" "
            "(`quadtune airframes` lists them)");
  EXPECT_EQ(error_of("[airframe]\npreset = 500\n"),
            "job.toml:2:10: airframe.preset: expected a string, got an integer");
}

TEST(AirframeTable, UnknownKeyListsTheKnownOnes) {
  EXPECT_EQ(error_of("[airframe]\npreset = \"x500\"\nm = 2\n"),
            "job.toml:3:5: airframe.m: unknown key; expected one of preset, mass, Ixx, Iyy, Izz, "
            "k_T, k_m, omega_max, tau_up, tau_down, esc_min, esc_max, c_d, c_r, K_t, R_a, rotors");
}

TEST(AirframeTable, ValuesOutOfRangeAreRefusedAtTheirLine) {
  EXPECT_EQ(error_of("[airframe]\npreset = \"x500\"\nmass = -2\n"),
            "job.toml:3:8: airframe.mass = -2: must be finite and > 0");
  EXPECT_EQ(error_of("[airframe]\npreset = \"x500\"\nesc_min = 1200\n"),
            "job.toml:1:1: airframe.esc_max = 1000: must be > esc_min = 1200 (command 1 must spin "
            "the rotor faster than command 0)");
  EXPECT_EQ(error_of("[airframe]\npreset = \"x500\"\nk_T = \"big\"\n"),
            "job.toml:3:7: airframe.k_T: expected a number, got a string");
}

TEST(AirframeTable, WeightTheRotorsCannotLiftIsRefused) {
  EXPECT_EQ(error_of("[airframe]\npreset = \"x500\"\nmass = 4\nomega_max = 500\n"),
            "job.toml:4:13: airframe.omega_max = 500: the four rotors at full speed (500 rad/s) "
            "give 8.54858 N, not more than the weight 39.2266 N; raise k_T or the top speed, or "
            "lower mass");
}

std::string rotors(int n) {
  std::string s = "[airframe]\npreset = \"x500\"\n";
  for (int i = 0; i < n; ++i) s += "[[airframe.rotors]]\nposition = [0.2, 0.2, 0]\nspin = 1\n";
  return s;
}

TEST(AirframeTable, ExactlyFourRotors) {
  EXPECT_EQ(error_of(rotors(6)),
            "job.toml:3:1: airframe.rotors: 6 rotors; exactly 4 are supported in this version");
  EXPECT_EQ(error_of(rotors(1)),
            "job.toml:3:1: airframe.rotors: 1 rotor; exactly 4 are supported in this version");
}

TEST(AirframeTable, EachRotorNeedsAPositionAndASpin) {
  std::string text = rotors(3) + "[[airframe.rotors]]\nposition = [0.2, 0.2, 0]\n";
  EXPECT_EQ(error_of(text),
            "job.toml:12:1: airframe.rotors[3].spin: missing; expected 1 (counter-clockwise seen "
            "from above) or -1 (clockwise)");
  text = rotors(3) + "[[airframe.rotors]]\nspin = -1\n";
  EXPECT_EQ(error_of(text),
            "job.toml:12:1: airframe.rotors[3].position: missing; expected [x, y, z], the hub from "
            "the CG in body FRD [m]");
  text = rotors(3) + "[[airframe.rotors]]\nposition = [0.2, 0.2]\nspin = 1\n";
  EXPECT_EQ(error_of(text),
            "job.toml:13:12: airframe.rotors[3].position: expected an array of three numbers [m]");
  text = rotors(3) + "[[airframe.rotors]]\nposition = [0.2, 0.2, 0]\nspin = 1\nccw = true\n";
  EXPECT_EQ(error_of(text),
            "job.toml:15:7: airframe.rotors[3].ccw: unknown key; expected one of position, spin");
}

TEST(AirframeTable, BadRotorIsRefusedAtItsEntry) {
  std::string text = rotors(3) + "[[airframe.rotors]]\nposition = [0.2, 0.2, 0]\nspin = 2\n";
  EXPECT_EQ(error_of(text),
            "job.toml:14:8: airframe.rotors[3].spin = 2: must be 1 (counter-clockwise seen from "
            "above) or -1 (clockwise)");
  text = rotors(3) + "[[airframe.rotors]]\nposition = [0, 0, -0.05]\nspin = 1\n";
  EXPECT_EQ(error_of(text),
            "job.toml:13:12: airframe.rotors[3].position = [0, 0, -0.05]: must be at least 0.001 m "
            "from the CG in x-y (a hub at the CG gives no roll or pitch torque)");
}

TEST(AirframeTable, RotorsThatCannotControlYawAreRefused) {
  // All four the same way round.
  std::string text = "[airframe]\npreset = \"x500\"\n";
  for (const char* p : {"[0.2, 0.2, 0]", "[-0.2, -0.2, 0]", "[0.2, -0.2, 0]", "[-0.2, 0.2, 0]"})
    text += std::string("[[airframe.rotors]]\nposition = ") + p + "\nspin = 1\n";
  EXPECT_EQ(error_of(text),
            "job.toml:3:1: airframe.rotors: the four rotors cannot control roll, pitch and yaw "
            "independently: the map from the squared rotor speeds to (roll, pitch, yaw torque, "
            "thrust) is singular; place the rotors around the CG, not on one line, with spin = 1 "
            "on one diagonal and spin = -1 on the other");
}

TEST(AirframeTable, AnotherPathNamesItsKeys) {
  const toml::table root = toml::parse("[scenarios.airframe]\npreset = \"x500\"\nmass = 0\n", std::string("j.toml"));
  try {
    (void)read_airframe_table(*root["scenarios"]["airframe"].as_table(), "scenarios[1].airframe");
    FAIL() << "no error";
  } catch (const JobError& e) {
    EXPECT_STREQ(e.what(), "j.toml:3:8: scenarios[1].airframe.mass = 0: must be finite and > 0");
  }
}

TEST(AirframeTable, WrittenTableReadsBackToTheAirframe) {
  Airframe a;
  a.mass = 2.25;
  a.rotors[1].position = {-0.18, -0.17, -0.04};
  a.c_r = 0;
  const std::string text = airframe_table_toml(a, "x500");
  const Airframe b = read(text);
  EXPECT_EQ(b.mass, a.mass);
  EXPECT_EQ(b.c_r, 0.0);
  EXPECT_EQ(b.K_t, a.K_t);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(b.rotors[i].position, a.rotors[i].position) << i;
    EXPECT_EQ(b.rotors[i].spin, a.rotors[i].spin) << i;
  }
  const auto& sc = px4::airframe_schema();
  for (const auto& f : sc.fields) {
    if (f.type == schema::Type::Number) {
      EXPECT_EQ(f.number(b), f.number(a)) << f.key;
    }
  }
}

TEST(AirframeTable, WrittenTableSaysWhatEachKeyIs) {
  const std::string text = airframe_table_toml(Airframe{}, "x500");
  EXPECT_EQ(text.rfind("[airframe]\npreset = \"x500\"", 0), 0u) << text;
  EXPECT_NE(text.find("mass = 2.0643076923076924"), std::string::npos) << text;
  EXPECT_NE(text.find("# [kg] mass\n"), std::string::npos) << text;
  EXPECT_NE(text.find("[[airframe.rotors]]\nposition = [0.174, 0.174, -0.05813087]"), std::string::npos) << text;
}

}  // namespace
}  // namespace quadtune
