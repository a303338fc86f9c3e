#pragma once
// One table per enum a user can name (job files, command-line flags, gain-set files): its
// names, their parse, and the "expected ..." text every front end prints.
//
// The case rule, the same for every enum: a name is matched ignoring ASCII case ("NT", "nt"
// and "Nt" are the same), and text quadtune writes always uses the canonical spelling, the
// first name listed for a value. Aliases (e.g. "dopri5" for "dp45") parse but are never
// written. docs/jobs.md states the rule once for all of them.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace quadtune {

/// ASCII case-insensitive equality, the case rule of every EnumTable.
inline bool equal_ignoring_case(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    auto low = [](char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; };
    if (low(a[i]) != low(b[i])) return false;
  }
  return true;
}

/// The names of an enum's values as a user writes them.
template <class E>
class EnumTable {
 public:
  struct Entry {
    E value;
    std::string_view name;  ///< canonical spelling (what quadtune writes)
    std::string_view doc;   ///< one line for help texts and docs/jobs.md; may be empty
  };
  struct Alias {
    std::string_view name;
    E value;
  };

  EnumTable(std::vector<Entry> entries, std::vector<Alias> aliases = {})
      : entries_(std::move(entries)), aliases_(std::move(aliases)) {}

  /// The value named `s` (canonical name or alias, ignoring ASCII case); nullopt otherwise.
  [[nodiscard]] std::optional<E> parse(std::string_view s) const {
    for (const Entry& e : entries_)
      if (equal_ignoring_case(s, e.name)) return e.value;
    for (const Alias& a : aliases_)
      if (equal_ignoring_case(s, a.name)) return a.value;
    return std::nullopt;
  }

  /// The canonical name of `v` ("?" for a value the table does not list).
  [[nodiscard]] std::string_view name(E v) const {
    for (const Entry& e : entries_)
      if (e.value == v) return e.name;
    return "?";
  }

  /// `"p2p" or "helix"`, `"bs3", "rk4" or "dp45"`: what an error message says was expected,
  /// quoted as a job file's TOML strings are (`quoted = false`: bare words, for command-line
  /// flags: `p2p or helix`).
  [[nodiscard]] std::string expected(bool quoted = true) const {
    const std::string q = quoted ? "\"" : "";
    std::string s;
    for (std::size_t i = 0; i < entries_.size(); ++i) {
      if (i > 0) s += i + 1 == entries_.size() ? " or " : ", ";
      s += q + std::string(entries_[i].name) + q;
    }
    return s;
  }

  /// The canonical names joined by `sep` ("p2p | helix" for a flag's help text).
  [[nodiscard]] std::string names(std::string_view sep = " | ") const {
    std::string s;
    for (std::size_t i = 0; i < entries_.size(); ++i) {
      if (i > 0) s += sep;
      s += entries_[i].name;
    }
    return s;
  }

  [[nodiscard]] const std::vector<Entry>& entries() const { return entries_; }
  [[nodiscard]] const std::vector<Alias>& aliases() const { return aliases_; }

 private:
  std::vector<Entry> entries_;
  std::vector<Alias> aliases_;
};

}  // namespace quadtune
