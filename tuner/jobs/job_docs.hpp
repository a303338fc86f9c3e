#pragma once
// The key tables of docs/jobs.md, generated from the schemas (core/schema.hpp), the enum
// tables (core/enums.hpp) and the optimizer registry. docs/jobs.md holds each between
//   <!-- schema:NAME -->  and  <!-- /schema:NAME -->
// markers; `quadtune schema --update docs/jobs.md` rewrites them and a test fails when the
// file differs from the generated text, so the docs cannot drift from the code.
#include <string>
#include <utility>
#include <vector>

namespace quadtune {

/// (NAME, markdown) for every generated block: top-level, controller, vehicle,
/// controller.options, cost, task, scenarios, simulation, optimizer, budget, uncertainty,
/// uncertainty.distribution, objective, constraints, validation, enums.
[[nodiscard]] std::vector<std::pair<std::string, std::string>> job_doc_tables();

/// `text` with every marked block replaced by its generated table; throws
/// std::invalid_argument for a block that is missing or not closed.
[[nodiscard]] std::string update_job_doc_tables(const std::string& text);

}  // namespace quadtune
