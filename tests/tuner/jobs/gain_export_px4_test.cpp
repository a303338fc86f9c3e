// PX4 exports (tuner/jobs/gain_export.hpp, docs/px4.md#loading-the-result-in-qgroundcontrol): a
// QGroundControl .params file and `param set` lines of the tuned parameters, read back the way
// QGroundControl and PX4 read them, and the rollback that restores the run's base values.
#include "tuner/jobs/gain_export.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/px4/params_file.hpp"
#include "core/px4/px4_gains.hpp"
#include "test_support.hpp"

namespace quadtune {
namespace {

using testing::TempDir;
using testing::write_file;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> f;
  std::istringstream in(line);
  for (std::string s; std::getline(in, s, sep);) f.push_back(s);
  return f;
}

double value_of(const GainSet& g, const std::string& name) {
  for (std::size_t i = 0; i < g.names.size(); ++i)
    if (g.names[i] == name) return g.values[static_cast<Eigen::Index>(i)];
  ADD_FAILURE() << name << " is not in the set";
  return 0.0;
}

void set_value(GainSet& g, const std::string& name, double v) {
  for (std::size_t i = 0; i < g.names.size(); ++i)
    if (g.names[i] == name) g.values[static_cast<Eigen::Index>(i)] = v;
}

/// The x500's set with values that need every float32 digit, and an integer setting changed.
GainSet tuned_x500() {
  GainSet g = px4::x500_gain_set();
  set_value(g, "MC_ROLLRATE_P", 0.123456789);
  set_value(g, "MPC_XY_P", 1.0 / 3.0);
  set_value(g, "MC_PITCHRATE_D", 4.2e-4);
  set_value(g, "MC_BAT_SCALE_EN", 1.0);
  g.name = "x500 tuned";
  g.source = "runs/x500/best.json";
  return px4::gain_set_of(px4::params_of(g), g.name, g.source);  // values as PX4 stores them
}

const std::vector<std::string> kRows = {"MPC_XY_P", "MC_ROLLRATE_P", "MC_PITCHRATE_D", "MC_BAT_SCALE_EN"};

TEST(GainExportPx4, ParamsRowsAreSortedTypedAndReadBackToTheSameFloat32) {
  const GainSet g = tuned_x500();
  ExportOptions o;
  o.only = kRows;
  const std::string text = export_gain_set(g, ExportFormat::Px4Params, o);
  std::vector<std::string> names;
  for (const std::string& line : lines_of(text)) {
    if (line.empty() || line[0] == '#') continue;
    const auto f = split(line, '\t');
    ASSERT_EQ(f.size(), 5u) << line;
    EXPECT_EQ(f[0], "1");
    EXPECT_EQ(f[1], "1");
    names.push_back(f[2]);
    const px4::ParamInfo* info = px4::find_parameter(f[2]);
    ASSERT_NE(info, nullptr) << f[2];
    EXPECT_EQ(f[4], info->type == px4::ParamType::Real32 ? "9" : "6") << line;
    // QGroundControl and PX4 read the text as a double and store a float32: the same one.
    char* end = nullptr;
    const double read = std::strtod(f[3].c_str(), &end);
    EXPECT_EQ(*end, '\0') << line;
    if (info->type == px4::ParamType::Real32)
      EXPECT_EQ(static_cast<float>(read), static_cast<float>(value_of(g, f[2]))) << line;
    else
      EXPECT_EQ(f[3], "1") << line;
  }
  EXPECT_EQ(names, (std::vector<std::string>{"MC_BAT_SCALE_EN", "MC_PITCHRATE_D", "MC_ROLLRATE_P", "MPC_XY_P"}));
  // quadtune's own reader gives back every value bit for bit.
  const px4::ParamsFile back = px4::read_params_text(text, "export.params");
  EXPECT_EQ(back.params_set, 4);
  EXPECT_TRUE(back.warnings.empty());
  for (const std::string& n : kRows) EXPECT_EQ(back.params.value(n), value_of(g, n)) << n;
}

TEST(GainExportPx4, IdsAreInEveryRowAndAreChecked) {
  ExportOptions o;
  o.only = kRows;
  o.sysid = 7;
  o.compid = 190;
  EXPECT_FALSE(o.validate());
  const std::string text = export_gain_set(tuned_x500(), ExportFormat::Px4Params, o);
  EXPECT_EQ(text.rfind("# Onboard parameters for Vehicle 7\n", 0), 0u) << text;
  for (const std::string& line : lines_of(text)) {
    if (line.empty() || line[0] == '#') continue;
    EXPECT_EQ(line.rfind("7\t190\t", 0), 0u) << line;
  }
  const px4::ParamsFile back = px4::read_params_text(text, "ids.params");
  EXPECT_EQ(back.sysid, 7);
  EXPECT_EQ(back.compid, 190);

  ExportOptions bad;
  bad.sysid = 256;
  ASSERT_TRUE(bad.validate());
  EXPECT_EQ(bad.validate()->rfind("--sysid = 256: expected a MAVLink system id 0..255", 0), 0u) << *bad.validate();
  bad.sysid = 0;
  bad.compid = -1;
  ASSERT_TRUE(bad.validate());
  EXPECT_EQ(bad.validate()->rfind("--compid = -1: expected a MAVLink component id 0..255", 0), 0u) << *bad.validate();
}

TEST(GainExportPx4, HeaderHasQGroundControlsLinesThenTheJobThenTheValidation) {
  ExportSource src;
  src.gains = tuned_x500();
  src.job = "x500-rates";
  src.tuned = kRows;
  const ExportOptions o = export_options_for(src);
  const std::string text = export_gain_set(src.gains, ExportFormat::Px4Params, o);
  std::vector<std::string> head;
  for (const std::string& line : lines_of(text)) {
    if (line.empty() || line[0] != '#') break;
    head.push_back(line);
  }
  ASSERT_GE(head.size(), 10u) << text;
  EXPECT_EQ(head[0], "# Onboard parameters for Vehicle 1");
  EXPECT_EQ(head[2], "# Stack: PX4 Pro");
  EXPECT_EQ(head[4], "# Version: 1.16.2");
  EXPECT_EQ(head.back(), "# Vehicle-Id Component-Id Name Value Type");
  auto at = [&head](const std::string& s) {
    for (std::size_t i = 0; i < head.size(); ++i)
      if (head[i].find(s) != std::string::npos) return static_cast<int>(i);
    return -1;
  };
  EXPECT_GT(at("Generated by quadtune export"), at("# Git Revision:"));
  EXPECT_GT(at("source: runs/x500/best.json"), at("Generated by quadtune export"));
  EXPECT_GT(at("# job: x500-rates"), at("source:"));
  EXPECT_GT(at("rows: the 4 parameters the tuning run tuned"), at("# job:"));
  EXPECT_GT(at("validation: none"), at("rows:"));
  EXPECT_LT(at("validation: none"), static_cast<int>(head.size()) - 1);
}

TEST(GainExportPx4, ShellLinesAreParamSetAndEveryCommentFitsNuttxsLineBuffer) {
  ExportOptions o;
  o.only = kRows;
  o.notes = {std::string(150, 'x') + " and a note long enough to need several lines of the shell, each one a comment"};
  o.validation = ExportValidation{};
  const GainSet g = tuned_x500();
  const std::string text = export_gain_set(g, ExportFormat::Px4Shell, o);
  std::vector<std::string> sets;
  std::string comments;
  for (const std::string& line : lines_of(text)) {
    EXPECT_LE(line.size(), 63u) << line;
    if (line.rfind("#", 0) == 0) {
      comments += line + "\n";
      continue;
    }
    const auto f = split(line, ' ');
    ASSERT_EQ(f.size(), 4u) << line;
    EXPECT_EQ(f[0] + " " + f[1], "param set");
    EXPECT_EQ(static_cast<float>(std::strtod(f[3].c_str(), nullptr)), static_cast<float>(value_of(g, f[2]))) << line;
    sets.push_back(f[2]);
  }
  EXPECT_EQ(sets, (std::vector<std::string>{"MC_BAT_SCALE_EN", "MC_PITCHRATE_D", "MC_ROLLRATE_P", "MPC_XY_P"}));
  EXPECT_NE(comments.find("each one a comment\n"), std::string::npos) << comments;
  EXPECT_NE(comments.find("# validation: none"), std::string::npos) << comments;
  EXPECT_NE(comments.find("MAVLink Console"), std::string::npos) << comments;
}

TEST(GainExportPx4, APaperControllersSetIsNotWrittenAsPx4Parameters) {
  const GainSet pc = paper_gains(ControllerKind::PC);
  const auto why = export_mismatch(pc, ExportFormat::Px4Params, "runs/pc/best.json");
  ASSERT_TRUE(why);
  EXPECT_EQ(why->rfind("px4-params exports the px4 controller's parameters; runs/pc/best.json holds pc gains", 0), 0u)
      << *why;
  EXPECT_THROW((void)export_gain_set(pc, ExportFormat::Px4Shell), std::invalid_argument);
  EXPECT_FALSE(export_mismatch(pc, ExportFormat::Cpp, "f"));
  EXPECT_FALSE(export_mismatch(tuned_x500(), ExportFormat::Px4Shell, "f"));
}

TEST(GainExportPx4, TheSelectionIsTheTunedParametersOrThoseThatDifferFromTheX500) {
  ExportSource src;
  src.gains = tuned_x500();
  src.tuned = {"MPC_XY_P", "MC_ROLLRATE_P"};
  EXPECT_EQ(export_selection(src).names, (std::vector<std::string>{"MC_ROLLRATE_P", "MPC_XY_P"}));
  src.tuned.clear();
  const ExportSelection differ = export_selection(src);
  EXPECT_EQ(differ.names, (std::vector<std::string>{"MC_BAT_SCALE_EN", "MC_PITCHRATE_D", "MC_ROLLRATE_P", "MPC_XY_P"}));
  EXPECT_NE(differ.note.find("differ from the x500's boot values"), std::string::npos) << differ.note;
  src.gains = px4::x500_gain_set();
  EXPECT_TRUE(export_selection(src).names.empty());
  src.gains = paper_gains(ControllerKind::PC);
  EXPECT_TRUE(export_selection(src).names.empty());
}

TEST(GainExportPx4, CppRos2AndMatlabOfAPx4SetWriteTheSelectionJsonTheWholeSet) {
  ExportSource src;
  src.gains = tuned_x500();
  src.tuned = {"MPC_XY_P", "MC_ROLLRATE_P"};
  const ExportOptions o = export_options_for(src);
  for (ExportFormat f : {ExportFormat::Cpp, ExportFormat::Ros2, ExportFormat::Matlab}) {
    const std::string text = export_gain_set(src.gains, f, o);
    SCOPED_TRACE(std::string(export_format_table().name(f)));
    EXPECT_NE(text.find("MPC_XY_P"), std::string::npos) << text;
    EXPECT_EQ(text.find("CA_ROTOR0_PX"), std::string::npos) << text;
  }
  const nlohmann::json j = nlohmann::json::parse(export_gain_set(src.gains, ExportFormat::Json, o));
  EXPECT_EQ(j["gains"].size(), px4::gain_set_names().size());
  EXPECT_EQ(parse_gain_set(j, "export").values, src.gains.values);
}

TEST(GainExportPx4, TheRollbackRestoresTheBaseValuesOfTheTunedParameters) {
  ExportSource src;
  src.gains = tuned_x500();
  src.tuned = {"MPC_XY_P", "MC_ROLLRATE_P"};
  src.base_values = {{"MPC_XY_P", 0.95}, {"MC_ROLLRATE_P", 0.15}};
  const Rollback r = rollback_of(src, "best.json");
  ASSERT_TRUE(r.gains) << r.missing;
  ExportOptions o = export_options_for(src);
  o.validation.reset();
  o.notes = rollback_notes(src, "out/tuned.params");
  const std::string text = export_gain_set(*r.gains, ExportFormat::Px4Params, o);
  const px4::ParamsFile back = px4::read_params_text(text, "tuned.rollback.params");
  EXPECT_EQ(back.params_set, 2);
  EXPECT_EQ(back.params.real("MPC_XY_P"), 0.95f);
  EXPECT_EQ(back.params.real("MC_ROLLRATE_P"), 0.15f);
  EXPECT_NE(text.find("# load this file to undo tuned.params"), std::string::npos) << text;
  EXPECT_EQ(text.find("validation"), std::string::npos) << text;
  // The untuned parameters are the set's own.
  EXPECT_EQ(value_of(*r.gains, "MC_PITCHRATE_D"), value_of(src.gains, "MC_PITCHRATE_D"));

  src.base_values.erase("MPC_XY_P");
  const Rollback partial = rollback_of(src, "old/best.json");
  EXPECT_FALSE(partial.gains);
  EXPECT_EQ(partial.missing.rfind("old/best.json has no base value of MPC_XY_P", 0), 0u) << partial.missing;
  src.tuned.clear();
  const Rollback none = rollback_of(src, "vehicle.params");
  EXPECT_FALSE(none.gains);
  EXPECT_EQ(none.missing.rfind("vehicle.params names no tuned gains", 0), 0u) << none.missing;
}

TEST(GainExportPx4, TheRollbackGoesBesideTheExport) {
  EXPECT_EQ(rollback_path("out/tuned.params", ExportFormat::Px4Params), "out/tuned.rollback.params");
  EXPECT_EQ(rollback_path("out/tuned", ExportFormat::Px4Params), "out/tuned.rollback.params");
  EXPECT_EQ(rollback_path("tuned.txt", ExportFormat::Px4Shell), "tuned.rollback.txt");
  EXPECT_EQ(rollback_path("tuned", ExportFormat::Px4Shell), "tuned.rollback");
}

TEST(GainExportPx4, ABestJsonGivesItsJobTunedNamesAndBaseValues) {
  TempDir dir("px4-export");
  nlohmann::json j = to_json(tuned_x500());
  j["job"] = "x500-rates";
  j["free"] = {"MPC_XY_P", "MC_ROLLRATE_P"};
  j["base_values"] = {{"MPC_XY_P", 0.95}, {"MC_ROLLRATE_P", 0.15}};
  write_file(dir / "best.json", j.dump());
  const ExportSource src = read_export_source(dir / "best.json");
  EXPECT_EQ(src.job, "x500-rates");
  EXPECT_EQ(src.tuned, (std::vector<std::string>{"MPC_XY_P", "MC_ROLLRATE_P"}));
  EXPECT_EQ(src.base_values.at("MC_ROLLRATE_P"), 0.15);

  j["free"] = {"MPC_XY_P", "NOT_A_PARAM"};
  write_file(dir / "bad.json", j.dump());
  try {
    (void)read_export_source(dir / "bad.json");
    FAIL() << "a free name that is not a gain was taken";
  } catch (const GainSetError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json: free holds \"NOT_A_PARAM\""), std::string::npos) << e.what();
  }

  // A QGroundControl file is a source too: its values, no run, no validation.
  std::ostringstream params;
  px4::write_params_file(params, px4::params_of(tuned_x500()), kRows);
  write_file(dir / "vehicle.params", params.str());
  const ExportSource vehicle = read_export_source(dir / "vehicle.params");
  EXPECT_EQ(vehicle.gains.controller, ControllerKind::PX4);
  EXPECT_TRUE(vehicle.tuned.empty());
  EXPECT_FALSE(vehicle.validation.verdict);
  EXPECT_EQ(export_selection(vehicle).names.size(), kRows.size());
}

}  // namespace
}  // namespace quadtune
