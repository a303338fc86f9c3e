#include "core/px4/params_file.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <ostream>
#include <sstream>

namespace quadtune::px4 {
namespace {

// MAV_PARAM_TYPE codes: 1..8 are the (u)int8..(u)int64 kinds, 9 REAL32, 10 REAL64.
constexpr int kFirstType = 1;
constexpr int kLastType = 10;
bool real_kind(int type) { return type >= 9; }

// What PX4 v1.16.2 reports as its git hash (the first 16 hex digits, as QGroundControl shows it).
constexpr std::string_view kPx4GitRevision = "54f0455ffcd75553";

std::string_view trim(std::string_view s) {
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; };
  while (!s.empty() && space(s.front())) s.remove_prefix(1);
  while (!s.empty() && space(s.back())) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  if (line.find('\t') != std::string_view::npos) {
    // QGroundControl's own layout: a tab ends every field, so an empty field counts.
    std::size_t start = 0;
    while (true) {
      const std::size_t tab = line.find('\t', start);
      fields.push_back(trim(line.substr(start, tab == std::string_view::npos ? tab : tab - start)));
      if (tab == std::string_view::npos) break;
      start = tab + 1;
    }
    return fields;
  }
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && line[i] == ' ') ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ') ++i;
    if (i > start) fields.push_back(line.substr(start, i - start));
  }
  return fields;
}

std::optional<long long> parse_integer(std::string_view s) {
  long long v = 0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  if (res.ec != std::errc{} || res.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

std::optional<double> parse_real(std::string_view s) {
  double v = 0.0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  if (res.ec != std::errc{} || res.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

bool starts_with_word(std::string_view s, std::string_view word) {
  if (s.size() < word.size()) return false;
  for (std::size_t i = 0; i < word.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[i])) != std::tolower(static_cast<unsigned char>(word[i])))
      return false;
  return s.size() == word.size() || s[word.size()] == ':' || s[word.size()] == ' ' || s[word.size()] == '\t';
}

// The rest of a "# Key: value" comment after `key`.
std::string_view header_value(std::string_view body, std::string_view key) {
  body.remove_prefix(key.size());
  body = trim(body);
  if (!body.empty() && body.front() == ':') body.remove_prefix(1);
  return trim(body);
}

class Reader {
 public:
  explicit Reader(std::string_view name) { file_.name = std::string(name); }

  ParamsFile read(std::string_view text) {
    int line_no = 0;
    std::size_t start = 0;
    while (start <= text.size()) {
      const std::size_t nl = text.find('\n', start);
      const std::string_view line = text.substr(start, nl == std::string_view::npos ? nl : nl - start);
      ++line_no;
      read_line(trim(line), line_no);
      if (nl == std::string_view::npos) break;
      start = nl + 1;
    }
    if (rows_ == 0)
      throw error(0, "no parameter rows in it, expected lines `sysid compid NAME VALUE TYPE` "
                     "(QGroundControl's .params layout)");
    if (file_.params_set == 0)
      throw error(0, "no PX4 parameter in it (an ArduPilot file has the same five columns); "
                     "expected names such as MC_ROLLRATE_P");
    return std::move(file_);
  }

 private:
  ParamsFileError error(int line, const std::string& what) const {
    const std::string where = line > 0 ? file_.name + ":" + std::to_string(line) : file_.name;
    return ParamsFileError(where + ": " + what, file_.name, line);
  }
  void warn(int line, const std::string& what) {
    file_.warnings.push_back(file_.name + ":" + std::to_string(line) + ": " + what);
  }

  void read_line(std::string_view line, int n) {
    if (line.empty()) return;
    if (line.front() == '#') {
      read_comment(trim(line.substr(1)), n);
      return;
    }
    const std::vector<std::string_view> f = split_fields(line);
    if (f.size() != 5)
      throw error(n, std::to_string(f.size()) + (f.size() == 1 ? " field" : " fields") +
                         ", expected 5 (sysid compid NAME VALUE TYPE, tab-separated)");
    const auto sysid = parse_integer(f[0]);
    if (!sysid || *sysid < 0 || *sysid > 255)
      throw error(n, "Vehicle-Id '" + std::string(f[0]) + "', expected a MAVLink system id 0..255");
    const auto compid = parse_integer(f[1]);
    if (!compid || *compid < 0 || *compid > 255)
      throw error(n, "Component-Id '" + std::string(f[1]) + "', expected a MAVLink component id 0..255");
    const std::string name(f[2]);
    const auto type = parse_integer(f[4]);
    if (!type || *type < kFirstType || *type > kLastType)
      throw error(n, name + " has type '" + std::string(f[4]) +
                         "', expected a MAVLink parameter type: 6 (INT32) or 9 (REAL32), or another of 1..10");
    const auto value = parse_real(f[3]);
    if (!value)
      throw error(n, name + " = '" + std::string(f[3]) + "' is not a number, expected a decimal number such as 0.15");
    if (!std::isfinite(*value))
      throw error(n, name + " = " + std::string(f[3]) + ", expected a finite number");
    if (!real_kind(static_cast<int>(*type)) && std::floor(*value) != *value)
      throw error(n, name + " = " + std::string(f[3]) + " with type " + std::string(f[4]) +
                         " (an integer type), expected an integer");

    if (rows_++ == 0) {
      file_.sysid = static_cast<int>(*sysid);
      file_.compid = static_cast<int>(*compid);
    }
    const ParamInfo* info = find_parameter(name);
    if (info == nullptr) {
      if (std::find(file_.unknown.begin(), file_.unknown.end(), name) == file_.unknown.end())
        file_.unknown.push_back(name);
      return;
    }
    const bool file_real = real_kind(static_cast<int>(*type));
    if (file_real != (info->type == ParamType::Real32))
      warn(n, name + " has type " + std::string(f[4]) + ", but PX4 stores it as " +
                  (info->type == ParamType::Real32 ? "REAL32 (9); the value is rounded to float32"
                                                   : "INT32 (6); the value is rounded to an integer"));
    if (const auto it = first_line_.find(name); it != first_line_.end())
      warn(n, name + " is set again (first on line " + std::to_string(it->second) + "); the later value is used");
    else
      first_line_.emplace(name, n);
    try {
      file_.params.set(name, *value);
    } catch (const std::invalid_argument& e) {
      throw error(n, e.what());
    }
    ++file_.params_set;
  }

  void read_comment(std::string_view body, int n) {
    if (starts_with_word(body, "Version")) {
      std::string_view v = header_value(body, "Version");
      v = v.substr(0, v.find_first_of(" \t"));  // "1.16.2 dev": the number is the first word
      if (!v.empty() && (v.front() == 'v' || v.front() == 'V')) v.remove_prefix(1);
      if (v.empty()) return;
      file_.version = std::string(v);
      if (v != "1.16" && v.substr(0, 5) != "1.16.")
        warn(n, "saved from firmware version " + std::string(v) + ", expected PX4 1.16.x: defaults and "
                "parameter meanings here are PX4 v" + std::string(kPx4Version) + "'s, so check the values");
    } else if (starts_with_word(body, "Stack")) {
      const std::string_view stack = header_value(body, "Stack");
      if (!stack.empty() && stack.find("PX4") == std::string_view::npos)
        warn(n, "saved from a '" + std::string(stack) + "' vehicle, expected PX4 (Stack: PX4 Pro)");
    }
  }

  ParamsFile file_;
  int rows_ = 0;
  std::map<std::string, int, std::less<>> first_line_;
};

std::vector<const ParamInfo*> sorted_rows(const std::vector<std::string>& names, const char* writer) {
  std::vector<const ParamInfo*> rows;
  for (const std::string& n : names) {
    const ParamInfo* info = find_parameter(n);
    if (info == nullptr)
      throw std::invalid_argument(std::string(writer) + ": " + n +
                                  " is not a PX4 parameter that quadtune reads (px4/parameters.hpp); "
                                  "expected a name such as MC_ROLLRATE_P");
    rows.push_back(info);
  }
  // The table's entries are unique, so their addresses are too, and sort by name.
  std::sort(rows.begin(), rows.end(), [](const ParamInfo* a, const ParamInfo* b) { return a->name < b->name; });
  rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
  return rows;
}

std::string row_value(const ParamInfo& info, const ParamSet& params) {
  std::string text = param_value_text(info.type, params.value(info.name));
  if (info.type == ParamType::Real32 && text.find_first_not_of("-0123456789") == std::string::npos) text += ".0";
  return text;
}

void check_id(int id, const char* what) {
  if (id < 0 || id > 255)
    throw std::invalid_argument(std::string("write_params_file: ") + what + " = " + std::to_string(id) +
                                ": not a MAVLink id; give one in 0..255");
}

}  // namespace

ParamsFile read_params_text(std::string_view text, std::string_view display_name) {
  return Reader(display_name).read(text);
}

ParamsFile read_params_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw ParamsFileError(path.string() + ": cannot be opened, expected a readable QGroundControl .params file",
                          path.string(), 0);
  std::ostringstream text;
  text << in.rdbuf();
  return read_params_text(text.str(), path.string());
}

void write_params_file(std::ostream& out, const ParamSet& params, const std::vector<std::string>& names, int sysid,
                       int compid, const std::vector<std::string>& header_comments) {
  check_id(sysid, "sysid");
  check_id(compid, "compid");
  const std::vector<const ParamInfo*> rows = sorted_rows(names, "write_params_file");
  out << "# Onboard parameters for Vehicle " << sysid << "\n"
      << "#\n"
      << "# Stack: PX4 Pro\n"
      << "# Vehicle: Multi-Rotor\n"
      << "# Version: " << kPx4Version << "\n"
      << "# Git Revision: " << kPx4GitRevision << "\n";
  if (!header_comments.empty()) {
    out << "#\n";
    for (const std::string& comment : header_comments) {
      // Each line of a comment stays a comment, so no comment can add a row.
      std::istringstream lines(comment);
      std::string line;
      bool any = false;
      while (std::getline(lines, line)) {
        any = true;
        out << (line.empty() ? "#" : line.front() == '#' ? line : "# " + line) << "\n";
      }
      if (!any) out << "#\n";
    }
  }
  out << "#\n"
      << "# Vehicle-Id Component-Id Name Value Type\n";
  for (const ParamInfo* info : rows)
    out << sysid << '\t' << compid << '\t' << info->name << '\t' << row_value(*info, params) << '\t'
        << static_cast<int>(info->type) << "\n";
}

void write_px4_shell(std::ostream& out, const ParamSet& params, const std::vector<std::string>& names) {
  for (const ParamInfo* info : sorted_rows(names, "write_px4_shell"))
    out << "param set " << info->name << ' ' << row_value(*info, params) << "\n";
}

}  // namespace quadtune::px4
