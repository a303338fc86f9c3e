#pragma once
// The schemas (core/schema.hpp) of the job-file tables that have no options struct of their
// own: the top level, whose values land in JobSpec, and [controller], read into a
// ControllerTable before the gain set and the search space are built from it. The other
// tables' schemas live with their structs (QuadParams, ControllerOptions, CostOptions, the
// Scenario tables, UncertaintySet, AggregateOptions, ConstraintOptions, ValidationOptions,
// the optimizers, StopCriteria); docs/jobs.md's key tables are generated from all of them.
#include <string>

#include "core/controllers/controller_kind.hpp"
#include "core/schema.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/optimizers/search_space.hpp"

namespace quadtune {

/// The scalar keys of [controller]; `free`, [controller.bounds] and [controller.options] are
/// Custom fields of its schema, read by hand.
struct ControllerTable {
  ControllerKind kind = ControllerKind::PC;
  std::string base_gains = "paper";  ///< "paper" or a gain-set file, relative to the job file
  double bounds_factor = 10.0;       ///< default bounds [g0 / f, f g0]
  Scale scale = Scale::Log;
};

/// The top level: name, seed, output, checkpoint_every, and every table (Custom fields).
[[nodiscard]] const schema::Schema<JobSpec>& job_schema();
/// [controller]: kind (required), base_gains, free, bounds_factor, scale, bounds, options.
[[nodiscard]] const schema::Schema<ControllerTable>& controller_table_schema();

}  // namespace quadtune
