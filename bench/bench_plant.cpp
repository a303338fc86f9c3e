// The plant's right-hand side alone (docs/model.md#2-plant): nominal (no disturbances) and
// perturbed (drag and gyroscopic torque on).
#include <benchmark/benchmark.h>

#include "bench/bench_common.hpp"
#include "core/plant.hpp"

namespace quadtune::bench {
namespace {

void run_plant(benchmark::State& state, bool perturbed) {
  const QuadParams p;
  const Plant plant(p, PlantOptions{perturbed, perturbed, Vec3(0.5, 0.0, 0.0)});
  RigidState x = flight_state();
  Wrench u;
  u.F = 2.8;
  u.tau_B = Vec3(1e-4, -2e-4, 3e-5);
  const Vec4 w(480.0, 470.0, 490.0, 475.0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(x);
    const RigidStateDerivative d = plant.derivative(x, u, w);
    benchmark::DoNotOptimize(d);
  }
}

void BM_PlantDerivative_Nominal(benchmark::State& state) { run_plant(state, false); }
void BM_PlantDerivative_Perturbed(benchmark::State& state) { run_plant(state, true); }

BENCHMARK(BM_PlantDerivative_Nominal);
BENCHMARK(BM_PlantDerivative_Perturbed);

}  // namespace
}  // namespace quadtune::bench

BENCHMARK_MAIN();
