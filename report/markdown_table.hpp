#pragma once
// Result tables as Markdown (GitHub pipe tables, for docs and the terminal) and as CSV
// (RFC 4180, for spreadsheets and scripts), plus the one number format both use.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace quadtune::report {

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;  ///< shorter rows are padded with empty cells

  /// Empty when usable; otherwise e.g. "table row 2 has 5 cells, the header has 4".
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// A pipe table with columns padded to equal width; '|' in a cell becomes "\|", line breaks
/// become spaces; a column whose non-empty cells are all numbers is right-aligned.
/// Throws std::invalid_argument with the validate() text.
[[nodiscard]] std::string to_markdown(const Table& table);

/// RFC 4180: records end with CRLF; a field holding a comma, a double quote, CR, LF or a
/// leading/trailing space is quoted, with its quotes doubled. Short rows are padded so every
/// record has as many fields as the header. Throws std::invalid_argument as to_markdown.
[[nodiscard]] std::string to_csv(const Table& table);

/// `significant` significant digits (clamped to 1..17), without trailing zeros: fixed notation
/// for 1e-3 <= |v| < 1e6 (integer digits are never dropped: 123456.7 -> "123457"), otherwise
/// scientific with a short exponent ("1.235e-5", "4e+7"). 0 and -0 give "0"; NaN "NaN",
/// infinities "inf" and "-inf". Locale-independent.
[[nodiscard]] std::string format_significant(double v, int significant = 4);

/// A fraction as a percentage with `significant` digits: 0.0123 -> "1.23 %".
[[nodiscard]] std::string format_percent(double fraction, int significant = 3);

/// True for text that format_significant or from_chars reads as a number (also "NaN", "inf").
[[nodiscard]] bool looks_numeric(std::string_view cell);

}  // namespace quadtune::report
