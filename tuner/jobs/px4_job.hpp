#pragma once
// What a px4 job adds to a job (docs/px4.md#tuning-jobs): the airframe flown and the px4
// scenarios. The gains, the search space, the uncertainty set, the objective, the constraints,
// the optimizer and the budget are the JobSpec's own, as for the paper's controllers.
#include <string>
#include <vector>

#include "core/px4/airframe.hpp"
#include "core/px4/px4_run.hpp"

namespace quadtune {

class TableReader;
struct JobSpec;

/// One [[scenarios]] entry of a px4 job: a px4 task with its wind, delay and options.
struct Px4Scenario {
  std::string label;
  double weight = 1.0;
  px4::RunOptions run;
};

struct Px4Job {
  px4::Airframe airframe;           ///< [airframe]; the x500 when the job has none
  std::vector<Px4Scenario> scenarios;
};

/// Reads a px4 job's own tables from the job's top level `root` into `job` ([airframe],
/// [[scenarios]], [uncertainty]) and refuses the paper model's ([vehicle], [task], [cost],
/// [simulation]). Throws JobError naming the file, line and key.
void read_px4_job_tables(TableReader& root, JobSpec& job);

}  // namespace quadtune
