// [[scenarios]] disturbance switches: each term of the plant preset can be set alone, and a
// key that would change nothing is refused with the key and line, not dropped.
#include <gtest/gtest.h>

#include "scenario_job.hpp"
#include "tuner/jobs/job.hpp"

namespace quadtune {
namespace {

using testing::error_of;
using testing::job_with;

TEST(JobScenarioTerms, DragAndWindOnTheNominalPlant) {
  const JobSpec j = parse_job_text(job_with("plant = \"nominal\"\ndrag = true\nwind = [1, 0, 0]\n"), "j.toml", ".");
  const SimSetup s = j.scenarios[0].scenario.setup();
  EXPECT_TRUE(s.terms.drag);
  EXPECT_FALSE(s.terms.gyroscopic);
  EXPECT_FALSE(s.terms.noise);
  EXPECT_EQ(j.scenarios[0].scenario.sample().wind_I, Vec3(1, 0, 0));
}

TEST(JobScenarioTerms, HeavierButNoNoise) {
  const JobSpec j = parse_job_text(job_with("plant = \"perturbed\"\nnoise = false\n"), "j.toml", ".");
  const SimSetup s = j.scenarios[0].scenario.setup();
  EXPECT_FALSE(s.terms.noise);
  EXPECT_TRUE(s.terms.drag);
  EXPECT_TRUE(s.terms.gyroscopic);
  EXPECT_DOUBLE_EQ(j.scenarios[0].scenario.sample().truth.m, 1.2 * QuadParams{}.m);
}

TEST(JobScenarioTerms, WindWithoutDragIsRefused) {
  const std::string e = error_of("plant = \"nominal\"\nwind = [1, 0, 0]\n");
  EXPECT_NE(e.find("j.toml:7:"), std::string::npos) << e;
  EXPECT_NE(e.find("scenarios[0].wind"), std::string::npos) << e;
  EXPECT_NE(e.find("drag = true"), std::string::npos) << e;
}

TEST(JobScenarioTerms, NoiseKeysWithNoiseOffAreRefused) {
  EXPECT_NE(error_of("plant = \"nominal\"\nnoise_variance = 1e-4\n").find("scenarios[0].noise_variance"),
            std::string::npos);
  EXPECT_NE(error_of("plant = \"perturbed\"\nnoise = false\nsensor_period = 0.01\n").find("scenarios[0].sensor_period"),
            std::string::npos);
  // Noise switched on for the nominal plant: its level is then meaningful.
  EXPECT_EQ(error_of("plant = \"nominal\"\nnoise = true\nnoise_variance = 1e-4\n"), "");
}

TEST(JobScenarioTerms, APerturbationFactorOnTheNominalPlantIsRefused) {
  const std::string e = error_of("plant = \"nominal\"\nperturbation_factor = 1.5\n");
  EXPECT_NE(e.find("scenarios[0].perturbation_factor"), std::string::npos) << e;
}

}  // namespace
}  // namespace quadtune
