#pragma once
// The study's answer as fronts (`reproduce --pareto`, docs/reproduce.md#the-powertracking-fronts):
// per controller and task of the paper profile, the front of tracking against above-hover
// electrical power on the nominal plant (TG's problem) and on TG-R's robust set, each a Pareto
// job whose run folder is DIR/pareto/<controller>-<task>-<nominal|robust>/. On the output side:
//
//   DIR/pareto/front-<task>-<plant>.svg  the four controllers' fronts on one plot (tracking on
//                                        x, power on y, each in its colour), the untuned gains
//                                        of each marked
//   DIR/pareto/fronts.md, .csv           per task, plant and controller: the front's size, its
//                                        hypervolume against one reference per task and plant
//                                        (1.1 x the nadir over the controllers' fronts), the knee
//   findings.md "The power–tracking fronts"  per task and plant, who dominates where
//                                        (study/front_dominance.hpp's rule)
// Every number comes from the runs' front.json files.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "study/front_dominance.hpp"
#include "study/study.hpp"
#include "study/study_figures.hpp"
#include "study/study_tables.hpp"

namespace quadtune {

/// "pc-p2p-nominal": the run folder's name under DIR/pareto/ (the job file is jobs/pareto-<name>.toml).
[[nodiscard]] std::string pareto_run_name(ControllerKind c, TaskKind t, const std::string& plant);

/// A finished run's front as the study keeps it (controller, task, plant and job_file are the
/// caller's to fill). Throws std::runtime_error naming front.json when it is not a front of
/// tracking and electrical power.
[[nodiscard]] ParetoFrontRecord read_pareto_front(const std::filesystem::path& run_dir);

/// The plants the fronts are on, in the tables' order.
[[nodiscard]] const std::vector<std::string>& pareto_plants();  // nominal, robust

/// The fronts of one task and plant, one per controller in the study's order (empty ones
/// included), named by the controllers' labels: what compare_fronts takes.
[[nodiscard]] std::vector<NamedFront> pareto_named_fronts(const StudyResult& r, TaskKind task,
                                                          const std::string& plant);

/// The hypervolume reference of one task and plant: per objective 1.1 x the nadir (the largest
/// value) over every controller's front, nadir + 0.1 |nadir| so that a negative nadir moves
/// outward too; nullopt when no front has a point.
[[nodiscard]] std::optional<std::array<double, 2>> pareto_reference(const StudyResult& r, TaskKind task,
                                                                    const std::string& plant);

/// front-<task>-<plant>: one panel, a line and markers per controller's front, the untuned
/// gains as a larger point of the same colour. Empty svg when no front of the task and plant
/// has a point.
[[nodiscard]] StudyFigure pareto_front_figure(const StudyResult& r, TaskKind task, const std::string& plant);

/// pareto/fronts: rows task x plant x controller.
[[nodiscard]] StudyTable pareto_fronts_table(const StudyResult& r);

/// The findings section "The power–tracking fronts"; empty without fronts. One bullet per task
/// and plant, its sentences computed by compare_fronts.
[[nodiscard]] std::string pareto_findings_markdown(const StudyResult& r);

/// Writes the figures and fronts.md / .csv into DIR/pareto/ (nothing without fronts).
void write_pareto_outputs(const StudyResult& r);

}  // namespace quadtune
