#pragma once
// The job whose held-out validation fails a known third of its runs, for the tests of
// validation (tests/tuner/robust/validation_test.cpp) and of `quadtune validate`
// (tests/cli/validate_cli_test.cpp): three scenarios, validation run i on scenario i mod 3.
// Without [uncertainty] each runs under the perturbed preset: "heavy" (5x the mass and
// inertia, clipped rotors) cannot fly and leaves the position limit within seconds, the two
// light ones complete. So exactly a third of the runs fail, whatever the noise seeds.
#include "job_builder.hpp"

namespace quadtune::testing {

inline JobBuilder known_failures_job_builder() {
  return JobBuilder()
      .name("known-failures")
      .task("p2p")
      .traj("T")
      .profile("paper")
      .scenario("nominal").label("light")
      .scenario("nominal", [](Scenario& s) { s.seed = 5; }).label("light again")
      .scenario("perturbed",
                [](Scenario& s) {
                  s.perturbation_factor = 5;
                  s.actuator = ActuatorMode::Clipped;
                })
      .label("heavy")
      .algorithm("csa")
      .nests(5)
      .max_generations(1);
}

}  // namespace quadtune::testing
