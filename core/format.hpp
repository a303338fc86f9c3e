#pragma once
// The one number format of user-facing text (validation messages, errors, generated docs):
// the shortest decimal text that reads back to the same double, so a message never rounds
// the value the user wrote (`step = 0.10000001` prints 0.10000001, not 0.1). Reports and
// tables that want a fixed number of significant digits use report::format_significant.
#include <array>
#include <charconv>
#include <string>

namespace quadtune {

/// Shortest decimal text that parses back to `v` ("-1", "0.0926", "1e-06", "nan", "inf").
inline std::string format_number(double v) {
  std::array<char, 64> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), res.ptr);
}

}  // namespace quadtune
