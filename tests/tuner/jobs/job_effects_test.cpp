// [[scenarios]] keys of the effects the paper's plant lacks (docs/jobs.md#scenarios): each
// reaches the setup's switch and the sample's magnitude; a key that would change nothing or
// an impossible value is refused with the key.
#include <gtest/gtest.h>

#include "scenario_job.hpp"
#include "tuner/jobs/job.hpp"

namespace quadtune {
namespace {

using testing::error_of;
using testing::job_with;

TEST(JobEffects, EveryKeyReachesTheSetupAndTheSample) {
  const JobSpec j = parse_job_text(
      job_with("plant = \"perturbed\"\nrotor_time_constant = 0.02\nmeasurement_delay = 0.01\n"
               "turbulence = 6.5\nturbulence_seed = 42\nwind = [1, 2, 0]\n"
               "initial_position_offset = [0.1, -0.2, 0.3]\n"
               "initial_attitude_offset = [0.05, 0, -0.1]\n"),
      "j.toml", ".");
  const Scenario& sc = j.scenarios[0].scenario;
  const SimSetup s = sc.setup();
  EXPECT_TRUE(s.terms.rotor_lag);
  EXPECT_TRUE(s.terms.delay);
  EXPECT_TRUE(s.terms.turbulence);
  const PlantSample p = sc.sample();
  EXPECT_EQ(p.rotor_time_constant, 0.02);
  EXPECT_EQ(p.measurement_delay, 0.01);
  EXPECT_EQ(s.delay_steps(p), 10);
  EXPECT_EQ(p.turbulence_w20, 6.5);
  EXPECT_EQ(p.turbulence_seed, 42u);
  EXPECT_EQ(p.initial_position_offset, Vec3(0.1, -0.2, 0.3));
  EXPECT_EQ(p.initial_attitude_offset, Vec3(0.05, 0.0, -0.1));
  EXPECT_FALSE(s.validate_sample(p));
}

TEST(JobEffects, TheDefaultsAreOff) {
  const JobSpec j = parse_job_text(job_with("plant = \"perturbed\"\n"), "j.toml", ".");
  const SimSetup s = j.scenarios[0].scenario.setup();
  EXPECT_FALSE(s.terms.rotor_lag);
  EXPECT_FALSE(s.terms.delay);
  EXPECT_FALSE(s.terms.turbulence);
}

TEST(JobEffects, TheGustSeedFollowsEachExpandedSeedUnlessGiven) {
  const JobSpec j = parse_job_text(
      job_with("plant = \"perturbed\"\nturbulence = 5\nseeds = [3, 4]\n"), "j.toml", ".");
  ASSERT_EQ(j.scenarios.size(), 2u);
  EXPECT_EQ(j.scenarios[0].scenario.sample().turbulence_seed, 3u);
  EXPECT_EQ(j.scenarios[1].scenario.sample().turbulence_seed, 4u);
  const JobSpec k = parse_job_text(
      job_with("plant = \"perturbed\"\nturbulence = 5\nturbulence_seed = 9\nseeds = [3, 4]\n"),
      "j.toml", ".");
  EXPECT_EQ(k.scenarios[0].scenario.sample().turbulence_seed, 9u);
  EXPECT_EQ(k.scenarios[1].scenario.sample().turbulence_seed, 9u);
}

TEST(JobEffects, TurbulenceWithoutDragIsRefused) {
  const std::string e = error_of("plant = \"nominal\"\nturbulence = 5\n");
  EXPECT_NE(e.find("j.toml:7:"), std::string::npos) << e;
  EXPECT_NE(e.find("scenarios[0].turbulence"), std::string::npos) << e;
  EXPECT_NE(e.find("drag = true"), std::string::npos) << e;
  EXPECT_EQ(error_of("plant = \"nominal\"\ndrag = true\nturbulence = 5\n"), "");
}

TEST(JobEffects, AGustSeedWithoutTurbulenceIsRefused) {
  const std::string e = error_of("plant = \"perturbed\"\nturbulence_seed = 3\n");
  EXPECT_NE(e.find("scenarios[0].turbulence_seed"), std::string::npos) << e;
}

TEST(JobEffects, ImpossibleValuesNameTheKey) {
  EXPECT_NE(error_of("rotor_time_constant = -0.1\n").find("rotor_time_constant"), std::string::npos);
  EXPECT_NE(error_of("rotor_time_constant = 0.0001\n").find("rotor_time_constant"),
            std::string::npos);
  EXPECT_NE(error_of("measurement_delay = 0.5\n").find("measurement_delay"), std::string::npos);
  EXPECT_NE(error_of("plant = \"perturbed\"\nturbulence = -1\n").find("turbulence"),
            std::string::npos);
  EXPECT_NE(error_of("initial_position_offset = [1, 2]\n").find("scenarios[0].initial_position_offset"),
            std::string::npos);
  EXPECT_NE(error_of("initial_attitude_offset = [2, 0, 0]\n").find("initial_attitude_offset"),
            std::string::npos);
  EXPECT_NE(error_of("turbulence_seed = -1\nturbulence = 1\ndrag = true\n").find("turbulence_seed"),
            std::string::npos);
}

}  // namespace
}  // namespace quadtune
