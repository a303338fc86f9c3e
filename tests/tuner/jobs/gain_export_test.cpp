// Gain exports (tuner/jobs/gain_export.hpp, docs/gains.md#exports): the ROS 2 parameters file and
// the MATLAB script give back every gain, bit for bit, when read the way those tools read them.
#include "tuner/jobs/gain_export.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/gain_set.hpp"

namespace quadtune {
namespace {

/// A gain set with values that need all 17 digits, a negative exponent and a whole number.
GainSet awkward(ControllerKind k) {
  GainSet g = paper_gains(k);
  for (Eigen::Index i = 0; i < g.values.size(); ++i)
    g.values[i] = i % 3 == 0 ? g.values[i] / 3.0 : i % 3 == 1 ? 1e-7 * (1 + i) : double(2 + i);
  g.name = "tuned\nacross two lines";
  g.source = "runs/x/best.json";
  return g;
}

struct YamlLine {
  int indent;
  std::string key, value;  // value empty for a mapping
};

/// The block-mapping subset of YAML the export writes: "key: value" or "key:" per line,
/// nesting by indentation, comments from '#'. Fails the test on anything else.
std::map<std::string, std::string> parse_yaml(const std::string& text) {
  std::map<std::string, std::string> flat;
  std::vector<std::pair<int, std::string>> path;  // indent, key
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const int indent = static_cast<int>(line.find_first_not_of(' '));
    const std::size_t colon = line.find(':');
    EXPECT_NE(colon, std::string::npos) << line;
    if (colon == std::string::npos) continue;
    const std::string key = line.substr(static_cast<std::size_t>(indent), colon - static_cast<std::size_t>(indent));
    std::string value = colon + 1 < line.size() ? line.substr(colon + 2) : "";
    while (!path.empty() && path.back().first >= indent) path.pop_back();
    std::string full;
    for (const auto& [_, k] : path) full += k + ".";
    full += key;
    if (value.empty()) path.emplace_back(indent, key);
    else flat[full] = value;
  }
  return flat;
}

double exact(const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  EXPECT_EQ(*end, '\0') << "not a number: " << s;
  return v;
}

TEST(GainExport, Ros2ParametersFileHoldsEveryGainAsADoubleUnderTheNode) {
  for (ControllerKind k : kAllControllerKinds) {
    const GainSet g = awkward(k);
    ExportOptions o;
    o.node = "/uav1/attitude_controller";
    const std::string text = export_gain_set(g, ExportFormat::Ros2, o);
    const auto flat = parse_yaml(text);
    const std::string base = "/uav1/attitude_controller.ros__parameters.";
    EXPECT_EQ(flat.at(base + "controller"), "\"" + std::string(controller_kind_name(k)) + "\"");
    ASSERT_EQ(flat.size(), g.names.size() + 1) << text;
    for (std::size_t i = 0; i < g.names.size(); ++i) {
      const std::string& v = flat.at(base + "gains." + g.names[i]);
      // A ROS 2 parameter is a double only if its literal is not an integer.
      EXPECT_NE(v.find_first_of(".eE"), std::string::npos) << v;
      EXPECT_EQ(exact(v), g.values[static_cast<Eigen::Index>(i)]) << g.names[i];
    }
  }
  EXPECT_EQ(export_gain_set(paper_gains(ControllerKind::PC), ExportFormat::Ros2).rfind("#", 0), 0u);
  EXPECT_NE(export_gain_set(paper_gains(ControllerKind::PC), ExportFormat::Ros2)
                .find("\nquadtune_controller:\n  ros__parameters:\n"),
            std::string::npos);
}

TEST(GainExport, NodeNamesAreCheckedAsRos2Does) {
  for (const char* ok : {"quadtune_controller", "/uav1/pid", "_x", "a/b/c"}) {
    ExportOptions o;
    o.node = ok;
    EXPECT_FALSE(o.validate()) << ok;
  }
  for (const char* bad : {"", "/", "1node", "uav 1", "a//b", "a/", "node-1", "a:b"}) {
    ExportOptions o;
    o.node = bad;
    const auto e = o.validate();
    ASSERT_TRUE(e) << bad;
    EXPECT_EQ(e->rfind("--node = " + std::string(bad) + ": expected a ROS 2 node name", 0), 0u) << *e;
  }
}

TEST(GainExport, MatlabScriptAssignsEveryGainAndTheStruct) {
  static const std::set<std::string> keywords = {
      "break", "case", "catch", "classdef", "continue", "else", "elseif", "end", "for",
      "function", "global", "if", "otherwise", "parfor", "persistent", "return", "spmd",
      "switch", "try", "while"};
  for (ControllerKind k : kAllControllerKinds) {
    const GainSet g = awkward(k);
    const std::string ctrl(controller_kind_name(k));
    const std::string text = export_gain_set(g, ExportFormat::Matlab);
    // The script's statements: "name = literal;" and "ctrl_gains.name = name;", comments '%'.
    std::map<std::string, double> vars;
    std::map<std::string, std::string> fields;
    bool has_struct = false;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] == '%') continue;
      ASSERT_EQ(line.back(), ';') << line;
      const std::size_t eq = line.find(" = ");
      ASSERT_NE(eq, std::string::npos) << line;
      const std::string lhs = line.substr(0, eq), rhs = line.substr(eq + 3, line.size() - eq - 4);
      if (lhs == ctrl + "_gains") {
        EXPECT_EQ(rhs, "struct()");
        has_struct = true;
      } else if (lhs.rfind(ctrl + "_gains.", 0) == 0) {
        EXPECT_TRUE(has_struct) << "the struct is made before its fields";
        fields[lhs.substr(ctrl.size() + 7)] = rhs;
      } else {
        // A MATLAB identifier: a letter, then letters, digits, underscores; at most 63.
        ASSERT_TRUE(std::isalpha(static_cast<unsigned char>(lhs[0]))) << lhs;
        for (char c : lhs) ASSERT_TRUE(std::isalnum(static_cast<unsigned char>(c)) || c == '_') << lhs;
        EXPECT_LE(lhs.size(), 63u);
        EXPECT_FALSE(keywords.count(lhs)) << lhs;
        vars[lhs] = exact(rhs);
      }
    }
    ASSERT_EQ(vars.size(), g.names.size());
    ASSERT_EQ(fields.size(), g.names.size());
    for (std::size_t i = 0; i < g.names.size(); ++i) {
      EXPECT_EQ(vars.at(g.names[i]), g.values[static_cast<Eigen::Index>(i)]) << g.names[i];
      EXPECT_EQ(fields.at(g.names[i]), g.names[i]);
    }
    EXPECT_EQ(text.find("tuned\nacross"), std::string::npos) << "a newline in a comment";
  }
}

ValidationFigures figures(std::size_t failures, double median) {
  ValidationFigures f;
  f.runs = 200;
  f.failures = failures;
  f.completed = 200;
  f.failure_upper_95 = failures == 0 ? 0.0149 : 0.05;
  f.median_L = median;
  f.worst_L = median + 2;
  f.infeasible_fraction = 0.01;
  for (const std::string& kind : validation_failure_kinds())
    f.reasons.emplace_back(kind, kind == "theorem1" ? failures : 0);
  return f;
}

/// A tuned set on held-out draws: `median` against the base's 62.89, `failures` against none.
ExportValidation validated(double median, std::size_t failures, bool forced = false) {
  ExportValidation v;
  v.verdict = validation_verdict(figures(failures, median), figures(0, 62.89), false, false, "the tuned gains");
  v.forced = forced;
  return v;
}

/// The lines of `text` before the first one that is not a comment behind `marker`, without it.
std::vector<std::string> header_comments(const std::string& text, const std::string& marker) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(marker, 0) != 0) break;
    out.push_back(line.substr(marker.size()));
  }
  return out;
}

bool any_contains(const std::vector<std::string>& lines, const std::string& part) {
  return std::any_of(lines.begin(), lines.end(), [&](const std::string& l) { return l.find(part) != std::string::npos; });
}

TEST(GainExport, ASetWorseThanItsBaseIsRefusedUnlessForcedAndThenCarriesTheWarning) {
  const ExportValidation worse = validated(90.06, 0);
  ASSERT_TRUE(worse.verdict->worse_than_base());
  const auto refusal = export_refusal(worse, "runs/x/best.json");
  ASSERT_TRUE(refusal);
  EXPECT_NE(refusal->find("runs/x/best.json"), std::string::npos) << *refusal;
  EXPECT_NE(refusal->find(worse.verdict->warnings()[0]), std::string::npos) << *refusal;
  EXPECT_NE(refusal->find("--force"), std::string::npos) << *refusal;
  // Any failure refuses a set, even one better than its base; a clean better set passes.
  EXPECT_TRUE(export_refusal(validated(50.0, 1), "f"));
  EXPECT_FALSE(export_refusal(validated(50.0, 0), "f"));
  EXPECT_FALSE(export_refusal(ExportValidation{}, "f"));  // no validation: exported as before

  // Forced: every format with comments says so in its header, and still reads back.
  ExportOptions o;
  o.validation = validated(90.06, 0, true);
  const GainSet g = awkward(ControllerKind::PC);
  const std::string warning = o.validation->verdict->warnings()[0];
  for (const auto& [format, marker] : std::vector<std::pair<ExportFormat, std::string>>{
           {ExportFormat::Cpp, "// "}, {ExportFormat::Ros2, "# "}, {ExportFormat::Matlab, "% "},
           {ExportFormat::Yaml, "# "}}) {
    const std::string text = export_gain_set(g, format, o);
    const auto head = header_comments(text, format == ExportFormat::Yaml ? "# " : marker.substr(0, 1));
    SCOPED_TRACE(std::string(export_format_table().name(format)));
    EXPECT_TRUE(any_contains(head, "validation WORSE THAN THE BASE GAINS")) << text;
    EXPECT_TRUE(any_contains(head, warning)) << text;
    EXPECT_TRUE(any_contains(head, "exported with --force")) << text;
    EXPECT_TRUE(any_contains(head, "base gains")) << text;
  }
  EXPECT_EQ(parse_yaml(export_gain_set(g, ExportFormat::Ros2, o)).size(), g.names.size() + 1);
  // JSON: the verdict as metadata, which an export of the export reads back.
  const nlohmann::json j = nlohmann::json::parse(export_gain_set(g, ExportFormat::Json, o));
  EXPECT_EQ(j["validation"]["comparison"]["verdict"], "worse than base");
  EXPECT_EQ(j["validation"]["exported_with_force"], true);
  const auto back = verdict_of_summary(j["validation"]);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->warnings(), o.validation->verdict->warnings());
  // CSV has no comments: its rows are as they were.
  EXPECT_EQ(export_gain_set(g, ExportFormat::Csv, o), export_gain_set(g, ExportFormat::Csv));
}

TEST(GainExport, AGainSetWithoutValidationSaysSoInItsHeader) {
  ExportOptions o;
  o.validation = ExportValidation{};
  const GainSet g = paper_gains(ControllerKind::PC);
  const std::string cpp = export_gain_set(g, ExportFormat::Cpp, o);
  EXPECT_TRUE(any_contains(header_comments(cpp, "//"), "carries no held-out validation")) << cpp;
  // Everything but the header is today's export.
  const std::string plain = export_gain_set(g, ExportFormat::Cpp);
  EXPECT_NE(cpp.find(plain.substr(plain.find("#pragma once"))), std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(export_gain_set(g, ExportFormat::Json, o));
  EXPECT_TRUE(j["validation"].is_null());
  EXPECT_EQ(parse_gain_set(j, "export").values, g.values);
}

}  // namespace
}  // namespace quadtune
