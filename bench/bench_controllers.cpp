// One compute() per controller at an in-flight operating point, on the concrete type (the
// simulation visits the variant once, outside its loop).
#include <benchmark/benchmark.h>

#include <variant>

#include "bench/bench_common.hpp"
#include "core/controllers/any_controller.hpp"
#include "core/gain_set.hpp"

namespace quadtune::bench {
namespace {

void BM_ControllerCompute(benchmark::State& state, ControllerKind kind) {
  const ControllerContext ctx{QuadParams{}, ControllerOptions{}};
  const AnyController any = make_controller(paper_gains(kind), ctx);
  Measurement y = flight_measurement();
  const Reference ref = flight_reference();
  const ControllerState cs = flight_controller_state();
  std::visit(
      [&](const auto& c) {
        for (auto _ : state) {
          benchmark::DoNotOptimize(y);
          const ControllerOutput out = c.compute(y, ref, cs);
          benchmark::DoNotOptimize(out);
        }
      },
      any);
}

BENCHMARK_CAPTURE(BM_ControllerCompute, PC, ControllerKind::PC);
BENCHMARK_CAPTURE(BM_ControllerCompute, WC, ControllerKind::WC);
BENCHMARK_CAPTURE(BM_ControllerCompute, MC, ControllerKind::MC);
BENCHMARK_CAPTURE(BM_ControllerCompute, SC, ControllerKind::SC);

}  // namespace
}  // namespace quadtune::bench

BENCHMARK_MAIN();
