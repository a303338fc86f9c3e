#pragma once
// The tuning job the population benchmarks time (bench_population, bench_robust_overhead,
// bench/mpi/bench_mpi_batch), built with the tests' job builder (tests/support/job_builder.hpp)
// rather than written out as TOML in each: PC on p2p-T (paper profile) from the paper's gains,
// every gain free in the default bounds [g0 / 10, 10 g0] on a log scale.
#include "tests/support/job_builder.hpp"

namespace quadtune::bench {

/// The job without scenarios (the nominal plant alone), optimizer or budget.
inline testing::JobBuilder pc_p2p_t_job() {
  return testing::JobBuilder().controller("pc").task("p2p").traj("T").profile("paper");
}

}  // namespace quadtune::bench
