// quadtune export: a gain set (best.json or any gain-set file) as JSON, CSV, YAML, C++, a ROS 2
// parameters file, a MATLAB script (docs/gains.md#exports), or for the px4 controller a
// QGroundControl .params file or `param set` lines with the rollback file beside it
// (docs/px4.md#loading-the-result-in-qgroundcontrol).
#include <fstream>
#include <iostream>

#include "app/command_registry.hpp"
#include "app/exit_codes.hpp"
#include "app/flag_errors.hpp"
#include "tuner/evaluation/checkpoint.hpp"
#include "tuner/jobs/gain_export.hpp"
#include "tuner/jobs/pareto_run.hpp"

namespace quadtune::app {
namespace {

struct ExportFlags {
  std::string file;
  std::string point;  ///< a Pareto run's front point: "knee" or its index
  std::string format = "json";
  std::string out;
  std::string node = ExportOptions{}.node;
  int sysid = ExportOptions{}.sysid;
  int compid = ExportOptions{}.compid;
  bool ids_given = false;  ///< --sysid or --compid was given
  bool force = false;
};

/// The set to export: a gain file, a run folder's best.json, or with --point one point of a
/// Pareto run's front (docs/pareto.md#outputs). Only the knee is validated: another point
/// carries no verdict, and says so.
ExportSource read_source(const ExportFlags& f) {
  namespace fs = std::filesystem;
  const fs::path given = f.file;
  const fs::path run = fs::is_directory(given) ? given : given.parent_path();
  if (f.point.empty()) return read_export_source(fs::is_directory(given) ? given / "best.json" : given);
  if (!fs::is_directory(given) && given.filename() != "best.json")
    throw UsageError("--point " + f.point + ": expected a Pareto run's folder (or its best.json), not " + f.file);
  ExportSource src = read_export_source(run / "best.json");
  const nlohmann::json front = read_front_json(run);
  src.gains = front_point_gains(run, f.point);
  const bool knee = f.point == "knee" || (front["knee"].is_number_unsigned() &&
                                          std::to_string(front["knee"].get<std::size_t>()) == f.point);
  if (!knee) {
    src.validation = ExportValidation{};
    src.validation.missing = "front point " + f.point + " carries no held-out validation (the run validated its knee "
                             "only): export it as json and check it with quadtune validate FILE.json --job " +
                             (run / "job.toml").string();
  }
  return src;
}

int run_export(const ExportFlags& f) {
  const ExportFormat fmt = parse_flag("--format", f.format, export_format_table());
  ExportOptions o;
  o.node = f.node;
  o.sysid = f.sysid;
  o.compid = f.compid;
  if (auto e = o.validate()) throw UsageError(*e);
  if (f.ids_given && fmt != ExportFormat::Px4Params)
    throw UsageError("--sysid and --compid apply to --format px4-params only (the MAVLink ids of its rows)");
  ExportSource src;
  try {
    src = read_source(f);
  } catch (const GainSetError& e) {
    throw UsageError(e.what());
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());
  }
  if (auto mismatch = export_mismatch(src.gains, fmt, f.file)) throw UsageError(*mismatch);
  const bool px4_file = fmt == ExportFormat::Px4Params || fmt == ExportFormat::Px4Shell;
  if (px4_file && export_selection(src).names.empty())
    throw UsageError(f.file + ": every parameter has the x500's boot value: nothing to load (" + f.format +
                     " writes the tuned parameters, or those that differ from the x500's boot values)");
  // A set its own validation says not to fly is a failed check, not bad input: exit 1, and
  // nothing written anywhere, so a pipeline cannot pick up a half-made file.
  if (auto refusal = export_refusal(src.validation, f.file); refusal && !f.force) {
    std::cerr << "quadtune export: refused: " << *refusal << "\n";
    return exit_code(ExitCode::Failed);
  }
  src.validation.forced = f.force;
  o = export_options_for(src, o);
  const std::string text = export_gain_set(src.gains, fmt, o);
  if (f.out.empty()) {
    std::cout << text;
    if (px4_file) std::cerr << "quadtune export: no rollback file on stdout; --out FILE writes one beside FILE\n";
  } else if (!px4_file) {
    write_file_atomically(f.out, text);
    std::cerr << "quadtune export: wrote " << f.out << "\n";
  } else {
    const Rollback rollback = rollback_of(src, f.file);
    std::string undo_path, undo_text;
    if (rollback.gains) {
      ExportOptions ro = o;
      ro.validation.reset();  // the verdict is the tuned set's, not the base's
      ro.notes = rollback_notes(src, f.out);
      undo_path = rollback_path(f.out, fmt).string();
      undo_text = export_gain_set(*rollback.gains, fmt, ro);
    }
    // The rollback first: a tuned file on disk always has its way back beside it.
    if (!undo_path.empty()) write_file_atomically(undo_path, undo_text);
    write_file_atomically(f.out, text);
    std::cerr << "quadtune export: wrote " << f.out << "\n";
    if (!undo_path.empty())
      std::cerr << "quadtune export: wrote " << undo_path << " (the base values: "
                << (fmt == ExportFormat::Px4Params ? "load it" : "paste it into the shell") << " to undo)\n";
    else
      std::cerr << "quadtune export: no rollback file: " << rollback.missing << "\n";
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
      "parameters file, a MATLAB script, or PX4 parameters for QGroundControl or PX4's shell "
      "(docs/gains.md#exports)");
  cmd->footer(
      "The file's header (JSON: its `validation` metadata) carries the verdict of the held-out "
      "validation that best.json holds, and its comparison with the base gains; a gain set "
      "without one says so. A set whose validation failed or that is worse than its base gains "
      "is refused (exit 1, nothing written) unless --force is given, which writes the warning "
      "into the file. px4-params and px4-shell write the parameters the run tuned, and with "
      "--out FILE also its rollback beside it (tuned.params: tuned.rollback.params), which "
      "holds their values before the run (docs/px4.md).");
  cmd->add_option("file", f->file,
                  "gain-set file: best.json (or the run's folder), data/gains/... or a QGroundControl .params file")
      ->required();
  cmd->add_option("--format", f->format, export_format_table().names())->capture_default_str();
  cmd->add_option("--point", f->point,
                  "a Pareto run's front point: \"knee\" or its index in front.csv (FILE is then the run's folder)");
  cmd->add_option("--node", f->node, "ros2: the node whose parameters the file sets (may carry a namespace, /uav1/name)")
      ->capture_default_str();
  cmd->add_option("--sysid", f->sysid, "px4-params: the MAVLink system id of every row (0..255)")->capture_default_str();
  cmd->add_option("--compid", f->compid, "px4-params: the MAVLink component id of every row (0..255)")
      ->capture_default_str();
  cmd->add_option("--out", f->out, "write to this file instead of stdout (px4-params, px4-shell: and its rollback)");
  cmd->add_flag("--force", f->force,
                "export a set whose validation failed or that is worse than its base gains (the "
                "warning goes into the file)");
  cmd->callback([f, cmd, &exit_code] {
    f->ids_given = cmd->count("--sysid") + cmd->count("--compid") > 0;
    exit_code = run_export(*f);
  });
});

}  // namespace
}  // namespace quadtune::app
