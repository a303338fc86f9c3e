#pragma once
// The output side of the study: what write_study_outputs (study.hpp) writes into DIR.
//
//   DIR/tables/<stem>.md, .csv       study_tables.hpp (cost_index, cost_L, errors_<task>,
//                                    reduction, tuning, details)
//   DIR/gains/<profile>/<ctrl>-<task>.json   the tuned gains: a gain-set file (best.json
//                                    schema) plus cost, base_cost, evaluations, stop_reason,
//                                    seed, profile, task and the untuned gains
//   DIR/figures/<stem>.svg           study_figures.hpp, the same SVG the report inlines
//   DIR/findings.md                  study_findings.hpp
//   DIR/report.html                  all of the above in one self-contained page
// Every file is written atomically (temporary file, fsync, rename), so a reader never sees
// half a table and an interrupted write leaves the previous version.
#include <cstdint>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "study/study.hpp"

namespace quadtune {

/// DIR-relative path of a tuning's gain file: gains/paper/pc-p2p.json.
std::filesystem::path tuned_gains_path(const TuningRecord& t);

/// The gain file's content; `seed` is the study's seed (the tuning's own derives from it).
nlohmann::json tuned_gains_json(const TuningRecord& t, std::uint64_t seed);

/// report.html's text.
std::string study_report_html(const StudyResult& r);

}  // namespace quadtune
