#include "tuner/jobs/gain_export.hpp"

#include <cctype>
#include <cstdio>
#include <functional>

#include <nlohmann/json.hpp>

namespace quadtune {

const EnumTable<ExportFormat>& export_format_table() {
  static const EnumTable<ExportFormat> t({
      {ExportFormat::Json, "json", "the gain-set file format"},
      {ExportFormat::Csv, "csv", "name,value rows"},
      {ExportFormat::Yaml, "yaml", "a YAML mapping"},
      {ExportFormat::Cpp, "cpp", "a C++ header with a constexpr struct"},
      {ExportFormat::Ros2, "ros2", "a ROS 2 parameters YAML file (--node)"},
      {ExportFormat::Matlab, "matlab", "a MATLAB script: one variable per gain and a struct"},
  });
  return t;
}

namespace {
std::string double_literal(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  // Keep a C++ literal a double.
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string yaml_quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

/// A ROS 2 name segment: a letter or underscore, then letters, digits, underscores.
bool ros_token(std::string_view t) {
  if (t.empty() || std::isdigit(static_cast<unsigned char>(t[0]))) return false;
  for (char c : t)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

/// MATLAB comments run to the end of the line; a newline in a name must not end one.
std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

std::string cpp_comment(std::string s) {
  for (size_t p; (p = s.find("*/")) != std::string::npos;) s.replace(p, 2, "* /");
  for (char& c : s)
    if (c == '\n') c = ' ';
  return s;
}
}  // namespace

std::optional<std::string> ExportOptions::validate() const {
  // ROS 2 node names: [A-Za-z_][A-Za-z0-9_]*, optionally after a namespace of such segments
  // ("/uav1/"); the parameters file keys the node by that fully qualified or plain name.
  std::string_view n = node;
  if (!n.empty() && n.front() == '/') n.remove_prefix(1);
  bool ok = !n.empty();
  while (ok && !n.empty()) {
    const std::size_t slash = n.find('/');
    ok = ros_token(n.substr(0, slash));
    if (slash == std::string_view::npos) break;
    n.remove_prefix(slash + 1);
    ok = ok && !n.empty();
  }
  if (!ok)
    return "--node = " + node +
           ": expected a ROS 2 node name (letters, digits and underscores, not starting with a "
           "digit), optionally after a namespace such as /uav1/";
  return std::nullopt;
}

ExportSource read_export_source(const std::filesystem::path& file) {
  ExportSource src;
  // One read: the gains and the validation they carry (GainSetError for anything unreadable).
  const nlohmann::json j = read_gain_set_json(file);
  src.gains = parse_gain_set(j, file.string());
  const nlohmann::json v = j.contains("validation") ? j["validation"] : nlohmann::json();
  src.validation.verdict = verdict_of_summary(v);
  if (!src.validation.verdict && v.is_object() && v.contains("error") && v["error"].is_string())
    src.validation.missing = "carries no held-out validation: it could not run (" +
                             v["error"].get<std::string>() + ")";
  return src;
}

std::optional<std::string> export_refusal(const ExportValidation& v, const std::string& file) {
  if (!v.verdict || !v.verdict->refused()) return std::nullopt;
  std::string msg = file + ": the held-out validation says not to fly this set (" +
                    v.verdict->headline() + ")";
  for (const std::string& w : v.verdict->warnings()) msg += "\n  " + w;
  return msg + "\n  --force exports it anyway, with this warning written into the file";
}

std::vector<std::string> export_validation_lines(const ExportValidation& v) {
  if (!v.verdict)
    return {"validation: none; this gain set " + v.missing +
            " (quadtune validate FILE --job JOB.toml gives one)"};
  std::vector<std::string> lines = verdict_lines(*v.verdict);
  if (v.forced && v.verdict->refused())
    lines.push_back("exported with --force although the validation refuses this set: do not fly it");
  return lines;
}

std::string export_gain_set(const GainSet& g, ExportFormat f, const ExportOptions& o) {
  const std::string ctrl(controller_kind_name(g.controller));
  std::string out;
  // The validation's verdict, as comment lines behind `marker` ("# ", "// ", "% ").
  auto notes = [&o](const std::string& marker, const std::function<std::string(std::string)>& clean) {
    std::string s;
    if (o.validation)
      for (const std::string& l : export_validation_lines(*o.validation)) s += marker + clean(l) + "\n";
    return s;
  };
  switch (f) {
    case ExportFormat::Json: {
      nlohmann::json j = to_json(g);
      if (o.validation) {
        const ExportValidation& v = *o.validation;
        if (v.verdict) {
          j["validation"] = verdict_summary_json(*v.verdict);
          if (v.forced && v.verdict->refused()) j["validation"]["exported_with_force"] = true;
        } else {
          j["validation"] = nullptr;
        }
        j["validation_note"] = export_validation_lines(v);
      }
      return j.dump(2) + "\n";
    }
    case ExportFormat::Csv:
      out = "controller,gain,value\n";
      for (size_t i = 0; i < g.names.size(); ++i)
        out += ctrl + "," + g.names[i] + "," + double_literal(g.values[static_cast<Eigen::Index>(i)]) + "\n";
      return out;
    case ExportFormat::Yaml:
      out = notes("# ", one_line) + "schema: " + std::string(kGainSetSchema) + "\ncontroller: " + ctrl + "\n";
      if (!g.name.empty()) out += "name: " + yaml_quote(g.name) + "\n";
      if (!g.source.empty()) out += "source: " + yaml_quote(g.source) + "\n";
      out += "gains:\n";
      for (size_t i = 0; i < g.names.size(); ++i)
        out += "  " + g.names[i] + ": " + double_literal(g.values[static_cast<Eigen::Index>(i)]) + "\n";
      return out;
    case ExportFormat::Cpp: {
      std::string upper = ctrl;
      for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      out = "// Generated by quadtune export: " + upper + " controller gains.\n";
      if (!g.name.empty()) out += "// " + cpp_comment(g.name) + "\n";
      if (!g.source.empty()) out += "// source: " + cpp_comment(g.source) + "\n";
      out += notes("// ", cpp_comment);
      out += "#pragma once\n\nnamespace quadtune_gains {\n\nstruct " + upper + "Gains {\n";
      for (size_t i = 0; i < g.names.size(); ++i)
        out += "  double " + g.names[i] + " = " + double_literal(g.values[static_cast<Eigen::Index>(i)]) + ";\n";
      out += "};\n\ninline constexpr " + upper + "Gains k" + upper + "Tuned{};\n\n}  // namespace quadtune_gains\n";
      return out;
    }
    case ExportFormat::Ros2: {
      // A parameters file for `ros2 run ... --ros-args --params-file FILE`: the gains as
      // double parameters gains.<name> of the node (double_literal() keeps every value a double).
      out = "# Generated by quadtune export: " + ctrl + " controller gains";
      if (!g.name.empty()) out += " (" + one_line(g.name) + ")";
      out += ".\n";
      if (!g.source.empty()) out += "# source: " + one_line(g.source) + "\n";
      out += notes("# ", one_line);
      out += o.node + ":\n  ros__parameters:\n    controller: " + yaml_quote(ctrl) + "\n    gains:\n";
      for (size_t i = 0; i < g.names.size(); ++i)
        out += "      " + g.names[i] + ": " + double_literal(g.values[static_cast<Eigen::Index>(i)]) + "\n";
      return out;
    }
    case ExportFormat::Matlab: {
      // One workspace variable per gain (what a Simulink model's gain blocks name) and the
      // same values in one struct, <ctrl>_gains.
      out = "% Generated by quadtune export: " + ctrl + " controller gains";
      if (!g.name.empty()) out += " (" + one_line(g.name) + ")";
      out += ".\n";
      if (!g.source.empty()) out += "% source: " + one_line(g.source) + "\n";
      out += notes("% ", one_line);
      for (size_t i = 0; i < g.names.size(); ++i)
        out += g.names[i] + " = " + double_literal(g.values[static_cast<Eigen::Index>(i)]) + ";\n";
      out += ctrl + "_gains = struct();\n";
      for (const std::string& n : g.names) out += ctrl + "_gains." + n + " = " + n + ";\n";
      return out;
    }
  }
  return out;
}

}  // namespace quadtune
