#pragma once
// A tuned gain set in the forms users load elsewhere (docs/gains.md#exports): JSON (the
// gain-set schema), CSV, YAML, a C++ header with a constexpr struct for flight code, a ROS 2
// parameters file, or a MATLAB/Simulink workspace script.
#include <optional>
#include <string>
#include <string_view>

#include "core/enum_table.hpp"
#include "core/gain_set.hpp"

namespace quadtune {

enum class ExportFormat { Json, Csv, Yaml, Cpp, Ros2, Matlab };

struct ExportOptions {
  /// ROS 2: the node whose parameters the file sets (a node name, optionally with its
  /// namespace: "quadtune_controller", "/uav1/attitude_controller").
  std::string node = "quadtune_controller";

  /// Empty, or what is wrong, naming `--node`.
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// `--format json|csv|yaml|cpp|ros2|matlab`.
const EnumTable<ExportFormat>& export_format_table();
std::string export_gain_set(const GainSet& g, ExportFormat f, const ExportOptions& o = {});

}  // namespace quadtune
