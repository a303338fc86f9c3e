// Gain exports (tuner/gain_export.hpp, docs/gains.md#exports): the ROS 2 parameters file and
// the MATLAB script give back every gain, bit for bit, when read the way those tools read them.
#include "tuner/gain_export.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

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

}  // namespace
}  // namespace quadtune
