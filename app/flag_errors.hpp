#pragma once
// How a command names the flag a bad value came from: `--task = loop: expected p2p or helix`,
// `--nests = 3: must be at least 5`. Enum flags parse through their EnumTable (one case rule,
// the table's expected text); a schema's violation is renamed from its job-file key path to
// the flag that set the key (core/schema.hpp: Violation::named).
#include <initializer_list>
#include <string>
#include <string_view>

#include "app/command_registry.hpp"
#include "core/enum_table.hpp"
#include "core/schema.hpp"

namespace quadtune::app {

/// `flag`'s value through its enum table; throws UsageError("<flag> = <value>: expected ...").
template <class E>
E parse_flag(std::string_view flag, const std::string& value, const EnumTable<E>& table) {
  const auto v = table.parse(value);
  if (!v) throw UsageError(std::string(flag) + " = " + value + ": expected " + table.expected(false));
  return *v;
}

/// Which flag sets which key of a schema ("nests" -> "--nests").
struct FlagFor {
  std::string_view key;
  std::string_view flag;
};

/// The violation named by the flag that sets its key; a key no flag sets keeps its key path.
inline std::string flag_message(const schema::Violation& v, std::initializer_list<FlagFor> flags) {
  for (const FlagFor& f : flags)
    if (f.key == v.key) return v.named(f.flag);
  return v.message;
}

}  // namespace quadtune::app
