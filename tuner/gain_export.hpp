#pragma once
// A tuned gain set in the forms users paste elsewhere: JSON (the gain-set schema), CSV,
// YAML, or a C++ header with a constexpr struct for flight code.
#include <optional>
#include <string>
#include <string_view>

#include "core/enum_table.hpp"
#include "core/gain_set.hpp"

namespace quadtune {

enum class ExportFormat { Json, Csv, Yaml, Cpp };

/// `--format json|csv|yaml|cpp`.
const EnumTable<ExportFormat>& export_format_table();
std::string export_gain_set(const GainSet& g, ExportFormat f);

}  // namespace quadtune
