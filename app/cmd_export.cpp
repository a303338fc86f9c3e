// quadtune export: a gain set (best.json or any gain-set file) as JSON, CSV, YAML, C++, a ROS 2
// parameters file or a MATLAB script (docs/gains.md#exports).
#include <fstream>
#include <iostream>

#include "app/command_registry.hpp"
#include "app/exit_codes.hpp"
#include "app/flag_errors.hpp"
#include "tuner/evaluation/checkpoint.hpp"
#include "tuner/jobs/gain_export.hpp"

namespace quadtune::app {
namespace {

struct ExportFlags {
  std::string file;
  std::string format = "json";
  std::string out;
  std::string node = ExportOptions{}.node;
  bool force = false;
};

int run_export(const ExportFlags& f) {
  const std::optional<ExportFormat> fmt = parse_flag("--format", f.format, export_format_table());
  ExportOptions o;
  o.node = f.node;
  if (auto e = o.validate()) throw UsageError(*e);
  ExportSource src;
  try {
    src = read_export_source(f.file);
  } catch (const GainSetError& e) {
    throw UsageError(e.what());
  }
  // A set its own validation says not to fly is a failed check, not bad input: exit 1, and
  // nothing written anywhere, so a pipeline cannot pick up a half-made file.
  if (auto refusal = export_refusal(src.validation, f.file); refusal && !f.force) {
    std::cerr << "quadtune export: refused: " << *refusal << "\n";
    return exit_code(ExitCode::Failed);
  }
  src.validation.forced = f.force;
  o.validation = src.validation;
  const std::string text = export_gain_set(src.gains, *fmt, o);
  if (f.out.empty()) {
    std::cout << text;
  } else {
    write_file_atomically(f.out, text);
    std::cerr << "quadtune export: wrote " << f.out << "\n";
  }
  if (f.force && src.validation.verdict && src.validation.verdict->refused())
    std::cerr << "quadtune export: --force: exported a set its validation refuses; the warning is in the file\n";
  return 0;
}

CommandRegistrar register_export(35, [](Command& root, int& exit_code) {
  auto f = std::make_shared<ExportFlags>();
  Command* cmd = root.add_subcommand(
      "export",
      "Export a gain set (e.g. a run's best.json) as json, csv, yaml, a C++ header, a ROS 2 "
      "parameters file or a MATLAB script (docs/gains.md#exports)");
  cmd->footer(
      "The file's header (JSON: its `validation` metadata) carries the verdict of the held-out "
      "validation that best.json holds, and its comparison with the base gains; a gain set "
      "without one says so. A set whose validation failed or that is worse than its base gains "
      "is refused (exit 1, nothing written) unless --force is given, which writes the warning "
      "into the file.");
  cmd->add_option("file", f->file, "gain-set file: best.json or data/gains/...")->required();
  cmd->add_option("--format", f->format, "json | csv | yaml | cpp | ros2 | matlab")->capture_default_str();
  cmd->add_option("--node", f->node, "ros2: the node whose parameters the file sets (may carry a namespace, /uav1/name)")
      ->capture_default_str();
  cmd->add_option("--out", f->out, "write to this file instead of stdout");
  cmd->add_flag("--force", f->force,
                "export a set whose validation failed or that is worse than its base gains (the "
                "warning goes into the file)");
  cmd->callback([f, &exit_code] { exit_code = run_export(*f); });
});

}  // namespace
}  // namespace quadtune::app
