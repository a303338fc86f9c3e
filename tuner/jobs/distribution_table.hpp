#pragma once
// One [uncertainty] entry of a job file, `key = { dist = "uniform", rel = 0.2 }` and the like
// (docs/jobs.md#uncertainty): shared by the paper model's keys and a px4 job's.
#include <string>

#include "tuner/jobs/table_reader.hpp"
#include "tuner/robust/uncertainty_set.hpp"

namespace quadtune {

/// The distribution of `target` written at `parent.key` as a table; `nominal` is what a relative
/// spread is relative to (0: only absolute forms). Throws JobError naming the key.
UncertainParameter read_distribution(TableReader& parent, const std::string& key, const UncertainTarget& target,
                                     double nominal);

}  // namespace quadtune
