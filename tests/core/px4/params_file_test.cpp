#include "core/px4/params_file.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <gtest/gtest.h>

namespace quadtune::px4 {
namespace {

const std::string kReference = std::string(QUADTUNE_SOURCE_DIR) + "/data/px4/x500-default.params";

std::vector<std::string> all_names() {
  std::vector<std::string> names;
  for (const ParamInfo& p : parameter_table()) names.push_back(p.name);
  return names;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::string file_text(const std::string& path) {
  std::ostringstream s;
  s << std::ifstream(path).rdbuf();
  return s.str();
}

std::string error_of(std::string_view text) {
  try {
    (void)read_params_text(text, "t.params");
  } catch (const ParamsFileError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Px4ParamsFile, ReadsTheReferenceFileOntoTheX500Values) {
  const ParamsFile f = read_params_file(kReference);
  EXPECT_EQ(f.name, kReference);
  EXPECT_EQ(f.params_set, 194);
  EXPECT_TRUE(f.unknown.empty());
  EXPECT_TRUE(f.warnings.empty());
  EXPECT_EQ(f.sysid, 1);
  EXPECT_EQ(f.compid, 1);
  EXPECT_EQ(f.version, std::nullopt);  // its header names PX4 v1.16.2 in prose only
  const ParamSet x500 = x500_params();
  for (const ParamInfo& p : parameter_table()) EXPECT_EQ(f.params.value(p.name), x500.value(p.name)) << p.name;
}

TEST(Px4ParamsFile, RoundTripsTheReferenceFileWithQGroundControlsLayout) {
  const ParamsFile first = read_params_file(kReference);
  std::ostringstream out;
  write_params_file(out, first.params, all_names(), first.sysid, first.compid, {"written by a test"});
  const std::string text = out.str();
  const ParamsFile second = read_params_text(text, "written.params");
  EXPECT_EQ(second.params.values(), first.params.values());
  EXPECT_EQ(second.params_set, 194);
  EXPECT_TRUE(second.warnings.empty()) << second.warnings.front();
  EXPECT_EQ(second.version, "1.16.2");

  const std::vector<std::string> lines = lines_of(text);
  const std::vector<std::string> header(lines.begin(), lines.begin() + 10);
  EXPECT_EQ(header, (std::vector<std::string>{"# Onboard parameters for Vehicle 1", "#", "# Stack: PX4 Pro",
                                              "# Vehicle: Multi-Rotor", "# Version: 1.16.2",
                                              "# Git Revision: 54f0455ffcd75553", "#", "# written by a test", "#",
                                              "# Vehicle-Id Component-Id Name Value Type"}));
  // The rows: five tab-separated columns, in the reference file's (sorted) order.
  std::vector<std::string> reference_names;
  for (const std::string& line : lines_of(file_text(kReference)))
    if (!line.empty() && line[0] != '#') reference_names.push_back(line.substr(4, line.find('\t', 4) - 4));
  std::vector<std::string> names;
  for (std::size_t i = 10; i < lines.size(); ++i) {
    const std::string& row = lines[i];
    EXPECT_EQ(std::count(row.begin(), row.end(), '\t'), 4) << row;
    EXPECT_EQ(row.find(' '), std::string::npos) << row;
    EXPECT_EQ(row.substr(0, 4), "1\t1\t") << row;
    names.push_back(row.substr(4, row.find('\t', 4) - 4));
  }
  EXPECT_EQ(names, reference_names);
  EXPECT_NE(text.find("\n1\t1\tMC_ROLLRATE_P\t0.15\t9\n"), std::string::npos);
  EXPECT_NE(text.find("\n1\t1\tMPC_THR_MAX\t1.0\t9\n"), std::string::npos);
  EXPECT_NE(text.find("\n1\t1\tCA_ROTOR_COUNT\t4\t6\n"), std::string::npos);
}

TEST(Px4ParamsFile, WritesEveryFloat32SoThatItReadsBackExactly) {
  ParamSet s;
  const std::vector<std::pair<std::string, float>> values{
      {"MC_ROLLRATE_P", 0.1f},        {"MC_ROLLRATE_I", 1e-12f},         {"MC_ROLLRATE_D", 1e-45f},
      {"MC_ROLLRATE_FF", 3.4028235e38f}, {"MC_ROLLRATE_K", 0.333333343f}, {"MC_PITCHRATE_P", -123456.789f},
      {"MC_PITCHRATE_I", 16777217.0f}, {"MC_PITCHRATE_D", 1.17549435e-38f}};
  std::vector<std::string> names;
  for (const auto& [n, v] : values) {
    s.set(n, v);
    names.push_back(n);
  }
  for (const bool shell : {false, true}) {
    std::ostringstream out;
    if (shell) {
      write_px4_shell(out, s, names);
    } else {
      write_params_file(out, s, names);
    }
    if (shell) {
      // Read the shell lines back through the same number parser, as rows.
      std::string rows;
      for (const std::string& line : lines_of(out.str())) {
        std::istringstream f(line);
        std::string param, set, name, value;
        f >> param >> set >> name >> value;
        EXPECT_EQ(param + " " + set, "param set");
        rows += "1\t1\t" + name + "\t" + value + "\t9\n";
      }
      EXPECT_EQ(read_params_text(rows, "shell").params.values(), s.values());
    } else {
      EXPECT_EQ(read_params_text(out.str(), "file").params.values(), s.values());
    }
  }
}

TEST(Px4ParamsFile, WritesShellLinesSortedWithTheSameNumbers) {
  ParamSet s = x500_params();
  std::ostringstream out;
  write_px4_shell(out, s, {"MPC_THR_HOVER", "CA_ROTOR_COUNT", "MC_ROLLRATE_P", "CA_ROTOR_COUNT"});
  EXPECT_EQ(out.str(),
            "param set CA_ROTOR_COUNT 4\n"
            "param set MC_ROLLRATE_P 0.15\n"
            "param set MPC_THR_HOVER 0.6\n");
}

TEST(Px4ParamsFile, WriterRefusesUnknownNames) {
  std::ostringstream out;
  try {
    write_params_file(out, ParamSet{}, {"MC_ROLL_P", "ATC_RAT_RLL_P"});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "write_params_file: ATC_RAT_RLL_P is not a PX4 parameter that quadtune reads "
                 "(px4/parameters.hpp); expected a name such as MC_ROLLRATE_P");
  }
  EXPECT_THROW(write_params_file(out, ParamSet{}, {"MC_ROLL_P"}, 256), std::invalid_argument);
}

TEST(Px4ParamsFile, AcceptsSpacesCrLfCommentsAndBlankLines) {
  const ParamsFile f = read_params_text(
      "# a comment\r\n"
      "\r\n"
      "7 2 MC_ROLL_P 7.5 9\r\n"
      "  1\t1\tCA_ROTOR_COUNT\t4\t6  \r\n",
      "t.params");
  EXPECT_EQ(f.params_set, 2);
  EXPECT_EQ(f.sysid, 7);
  EXPECT_EQ(f.compid, 2);
  EXPECT_EQ(f.params.real("MC_ROLL_P"), 7.5f);
  EXPECT_EQ(f.params.integer("CA_ROTOR_COUNT"), 4);
  EXPECT_EQ(f.params.values().size(), 2u);  // the rest keeps PX4's defaults
}

TEST(Px4ParamsFile, CountsAndListsUnknownNamesInFileOrder) {
  const ParamsFile f = read_params_text(
      "1\t1\tSYS_AUTOSTART\t4001\t6\n"
      "1\t1\tMC_ROLL_P\t7\t9\n"
      "1\t1\tBAT1_N_CELLS\t4\t6\n"
      "1\t1\tSYS_AUTOSTART\t4001\t6\n"
      "1\t100\tCAM_MODE\t1\t2\n",
      "t.params");
  EXPECT_EQ(f.params_set, 1);
  EXPECT_EQ(f.unknown, (std::vector<std::string>{"SYS_AUTOSTART", "BAT1_N_CELLS", "CAM_MODE"}));
}

TEST(Px4ParamsFile, LaterRowsWinAndAreReported) {
  const ParamsFile f = read_params_text(
      "1\t1\tMC_ROLL_P\t7\t9\n"
      "1\t1\tMC_ROLL_P\t8\t9\n",
      "t.params");
  EXPECT_EQ(f.params.real("MC_ROLL_P"), 8.0f);
  EXPECT_EQ(f.params_set, 2);
  EXPECT_EQ(f.warnings,
            (std::vector<std::string>{
                "t.params:2: MC_ROLL_P is set again (first on line 1); the later value is used"}));
}

TEST(Px4ParamsFile, ARowWithoutFiveFieldsNamesFileAndLine) {
  EXPECT_EQ(error_of("# header\n1\t1\tMC_ROLL_P\t7\t9\n1\t1\tMC_PITCH_P\t7\n"),
            "t.params:3: 4 fields, expected 5 (sysid compid NAME VALUE TYPE, tab-separated)");
  EXPECT_EQ(error_of("1 1 MC_ROLL_P 7 9 extra\n"),
            "t.params:1: 6 fields, expected 5 (sysid compid NAME VALUE TYPE, tab-separated)");
}

TEST(Px4ParamsFile, ABadValueTypeOrIdIsAnError) {
  EXPECT_EQ(error_of("1\t1\tMC_ROLL_P\t0.1.5\t9\n"),
            "t.params:1: MC_ROLL_P = '0.1.5' is not a number, expected a decimal number such as 0.15");
  EXPECT_EQ(error_of("1\t1\tMC_ROLL_P\t\t9\n"),
            "t.params:1: MC_ROLL_P = '' is not a number, expected a decimal number such as 0.15");
  EXPECT_EQ(error_of("1\t1\tMC_ROLL_P\tnan\t9\n"), "t.params:1: MC_ROLL_P = nan, expected a finite number");
  EXPECT_EQ(error_of("1\t1\tCA_METHOD\t1.5\t6\n"),
            "t.params:1: CA_METHOD = 1.5 with type 6 (an integer type), expected an integer");
  EXPECT_EQ(error_of("1\t1\tMC_ROLL_P\t7\t11\n"),
            "t.params:1: MC_ROLL_P has type '11', expected a MAVLink parameter type: 6 (INT32) or 9 (REAL32), "
            "or another of 1..10");
  EXPECT_EQ(error_of("x\t1\tMC_ROLL_P\t7\t9\n"), "t.params:1: Vehicle-Id 'x', expected a MAVLink system id 0..255");
  EXPECT_EQ(error_of("1\t1\tMC_ROLL_P\t1e39\t9\n"),
            "t.params:1: MC_ROLL_P = 1e+39: outside float32's range; give a value within +-3.4028235e38");
}

TEST(Px4ParamsFile, OtherMavlinkTypesAreReadAndAMismatchWithPx4IsReported) {
  const ParamsFile f = read_params_text(
      "1\t1\tCA_ROTOR_COUNT\t4.000000\t9\n"  // mavlogdump writes every value as REAL32
      "1\t1\tMC_ROLL_P\t7\t6\n"
      "1\t1\tACRO_OPTIONS\t0\t2\n",
      "t.params");
  EXPECT_EQ(f.params.integer("CA_ROTOR_COUNT"), 4);
  EXPECT_EQ(f.params.real("MC_ROLL_P"), 7.0f);
  EXPECT_EQ(f.warnings,
            (std::vector<std::string>{
                "t.params:1: CA_ROTOR_COUNT has type 9, but PX4 stores it as INT32 (6); the value is rounded to "
                "an integer",
                "t.params:2: MC_ROLL_P has type 6, but PX4 stores it as REAL32 (9); the value is rounded to "
                "float32"}));
}

TEST(Px4ParamsFile, AnArduPilotFileIsRefused) {
  EXPECT_EQ(error_of("# Onboard parameters for Vehicle 1\n"
                     "#\n"
                     "# Vehicle-Id Component-Id Name Value Type\n"
                     "1\t1\tATC_RAT_RLL_P\t0.135\t9\n"
                     "1\t1\tATC_RAT_PIT_P\t0.135\t9\n"),
            "t.params: no PX4 parameter in it (an ArduPilot file has the same five columns); expected names "
            "such as MC_ROLLRATE_P");
  EXPECT_EQ(error_of("# only comments\n\n"),
            "t.params: no parameter rows in it, expected lines `sysid compid NAME VALUE TYPE` (QGroundControl's "
            ".params layout)");
}

TEST(Px4ParamsFile, WarnsOfAnotherFirmwareVersionOrStack) {
  const ParamsFile old = read_params_text(
      "# Onboard parameters for Vehicle 1\n"
      "#\n"
      "# Stack: PX4 Pro\n"
      "# Version: 1.15.4 \n"
      "1\t1\tMC_ROLL_P\t7\t9\n",
      "t.params");
  EXPECT_EQ(old.version, "1.15.4");
  EXPECT_EQ(old.warnings, (std::vector<std::string>{
                              "t.params:4: saved from firmware version 1.15.4, expected PX4 1.16.x: defaults and "
                              "parameter meanings here are PX4 v1.16.2's, so check the values"}));
  EXPECT_TRUE(read_params_text("# Version: 1.16.0 dev\n1\t1\tMC_ROLL_P\t7\t9\n", "t").warnings.empty());
  EXPECT_TRUE(read_params_text("# Version v1.16.2\n1\t1\tMC_ROLL_P\t7\t9\n", "t").warnings.empty());
  EXPECT_EQ(read_params_text("# Stack: ArduPilot\n1\t1\tMC_ROLL_P\t7\t9\n", "t").warnings,
            (std::vector<std::string>{"t:1: saved from a 'ArduPilot' vehicle, expected PX4 (Stack: PX4 Pro)"}));
}

TEST(Px4ParamsFile, AMissingFileIsAnError) {
  try {
    (void)read_params_file("/nonexistent/x.params");
    FAIL() << "expected ParamsFileError";
  } catch (const ParamsFileError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/x.params: cannot be opened, expected a readable QGroundControl .params file");
    EXPECT_EQ(e.line(), 0);
  }
}

}  // namespace
}  // namespace quadtune::px4
