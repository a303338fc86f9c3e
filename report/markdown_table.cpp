#include "report/markdown_table.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <stdexcept>

namespace quadtune::report {

namespace {

void throw_if_invalid(const Table& t) {
  if (auto err = t.validate()) throw std::invalid_argument(*err);
}

std::size_t display_width(std::string_view s) {
  std::size_t n = 0;
  for (unsigned char c : s)
    if ((c & 0xC0u) != 0x80u) ++n;
  return n;
}

std::string markdown_cell(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '|') {
      out += "\\|";
    } else if (c == '\r' || c == '\n') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      out += ' ';  // a pipe-table row cannot span lines
    } else {
      out += c;
    }
  }
  return out;
}

std::string csv_field(std::string_view text) {
  const bool quote = text.find_first_of(",\"\r\n") != std::string_view::npos ||
                     (!text.empty() && (text.front() == ' ' || text.back() == ' '));
  if (!quote) return std::string(text);
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

std::string chars(double v, std::chars_format fmt, int precision) {
  std::array<char, 64> buf{};
  auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v, fmt, precision);
  if (ec != std::errc{}) return "NaN";
  return std::string(buf.data(), end);
}

void strip_zeros(std::string& digits) {
  if (digits.find('.') == std::string::npos) return;
  while (digits.back() == '0') digits.pop_back();
  if (digits.back() == '.') digits.pop_back();
}

}  // namespace

std::optional<std::string> Table::validate() const {
  if (header.empty()) return "table.header: must have at least one column";
  for (std::size_t r = 0; r < rows.size(); ++r)
    if (rows[r].size() > header.size())
      return "table row " + std::to_string(r + 1) + " has " + std::to_string(rows[r].size()) +
             " cells, the header has " + std::to_string(header.size());
  return std::nullopt;
}

bool looks_numeric(std::string_view cell) {
  if (cell == "NaN" || cell == "nan" || cell == "inf" || cell == "-inf" || cell == "+inf")
    return true;
  if (!cell.empty() && cell.front() == '+') cell.remove_prefix(1);
  if (cell.empty()) return false;
  double v = 0.0;
  auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
  return ec == std::errc{} && ptr == cell.data() + cell.size();
}

std::string format_percent(double fraction, int significant) {
  return format_significant(100.0 * fraction, significant) + " %";
}

std::string format_significant(double v, int significant) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (v == 0.0) return "0";
  significant = std::clamp(significant, 1, 17);
  const double a = std::abs(v);
  if (a >= 1e-3 && a < 1e6) {
    const int int_digits = static_cast<int>(std::floor(std::log10(a))) + 1;
    std::string s = chars(v, std::chars_format::fixed, std::max(0, significant - int_digits));
    strip_zeros(s);
    if (s == "-0") s = "0";
    double rounded = 0.0;
    std::from_chars(s.data(), s.data() + s.size(), rounded);
    if (std::abs(rounded) < 1e6) return s;
    // Rounding carried 999999.7 up to a million: fall through to scientific.
  }
  std::string s = chars(v, std::chars_format::scientific, significant - 1);
  const std::size_t e = s.find('e');
  std::string mantissa = s.substr(0, e);
  strip_zeros(mantissa);
  std::string exponent = s.substr(e + 1);  // "-05", "+07"
  const char sign = exponent.front();
  exponent.erase(0, 1);
  while (exponent.size() > 1 && exponent.front() == '0') exponent.erase(0, 1);
  return mantissa + "e" + (sign == '-' ? "-" : "+") + exponent;
}

std::string to_markdown(const Table& table) {
  throw_if_invalid(table);
  const std::size_t n = table.header.size();
  std::vector<std::vector<std::string>> cells;
  cells.reserve(table.rows.size() + 1);
  cells.emplace_back();
  for (const std::string& h : table.header) cells.back().push_back(markdown_cell(h));
  for (const auto& row : table.rows) {
    cells.emplace_back();
    for (std::size_t c = 0; c < n; ++c)
      cells.back().push_back(c < row.size() ? markdown_cell(row[c]) : std::string());
  }
  std::vector<std::size_t> width(n, 3);  // "---" is the shortest delimiter
  std::vector<bool> numeric(n, true);
  std::vector<bool> any_value(n, false);
  for (std::size_t r = 0; r < cells.size(); ++r)
    for (std::size_t c = 0; c < n; ++c) {
      width[c] = std::max(width[c], display_width(cells[r][c]));
      if (r == 0 || cells[r][c].empty()) continue;
      any_value[c] = true;
      if (!looks_numeric(cells[r][c])) numeric[c] = false;
    }
  auto line = [&](const std::vector<std::string>& row, bool body) {
    std::string s = "|";
    for (std::size_t c = 0; c < n; ++c) {
      const std::size_t pad = width[c] - display_width(row[c]);
      const bool right = body && numeric[c] && any_value[c];
      s += ' ';
      if (right) s.append(pad, ' ');
      s += row[c];
      if (!right) s.append(pad, ' ');
      s += " |";
    }
    s += '\n';
    return s;
  };
  std::string out = line(cells[0], false);
  out += "|";
  for (std::size_t c = 0; c < n; ++c) {
    const bool right = numeric[c] && any_value[c];
    out += ' ';
    out += std::string(width[c] - (right ? 1 : 0), '-');
    if (right) out += ':';
    out += " |";
  }
  out += '\n';
  for (std::size_t r = 1; r < cells.size(); ++r) out += line(cells[r], true);
  return out;
}

std::string to_csv(const Table& table) {
  throw_if_invalid(table);
  const std::size_t n = table.header.size();
  std::string out;
  auto record = [&](const std::vector<std::string>& row) {
    for (std::size_t c = 0; c < n; ++c) {
      if (c) out += ',';
      if (c < row.size()) out += csv_field(row[c]);
    }
    out += "\r\n";
  };
  record(table.header);
  for (const auto& row : table.rows) record(row);
  return out;
}

}  // namespace quadtune::report
