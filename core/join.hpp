#pragma once
// "a, b, c": the lists of valid choices that error messages and --help texts name.
#include <string>
#include <string_view>

namespace quadtune {

/// The items of any range of strings (std::string, std::string_view, const char*) with
/// `separator` between them; "" for an empty range.
template <class Range>
std::string join(const Range& items, std::string_view separator = ", ") {
  std::string out;
  for (const auto& item : items) {
    if (!out.empty()) out += separator;
    out += item;
  }
  return out;
}

}  // namespace quadtune
