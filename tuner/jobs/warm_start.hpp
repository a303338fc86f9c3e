#pragma once
// [optimizer] warm_start = "DIR": a run that starts where a finished one ended, as Optuna users
// ask for (docs/jobs.md#warm-start). The points it takes from DIR:
//   - best.json's gains: the best point of a single-objective run, or a Pareto run's knee;
//   - front.json's points, when DIR is a Pareto run, in front order after the best.
// A single-objective run starts from the first (cuckoo search: nest 0; CMA-ES: its mean; the
// local methods and auto: their start point) instead of the base gains; NSGA-II puts them all in
// its initial population after the base gains. The base gains stay what the result is compared
// with. The files are read once, before anything is written, so a refused warm start leaves
// nothing behind; the points are a function of the files, so the run stays deterministic.
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tuner/jobs/job.hpp"

namespace quadtune {

struct WarmStart {
  std::filesystem::path dir;
  std::vector<Eigen::VectorXd> points;  ///< unit cube of this job's space, best first, no duplicates
};

/// The warm start of `job` (job.optimizer.warm_start, relative to job.base_dir), or none when
/// the job has none. Throws TuneRefused (bad input, exit 2) naming the folder when it is not a
/// finished run, was made for another controller or other free gains, or holds a point outside
/// this job's bounds.
[[nodiscard]] std::optional<WarmStart> load_warm_start(const JobSpec& job);

}  // namespace quadtune
