// [uncertainty] keys for the effects beyond the paper (docs/jobs.md#uncertainty): the rotor
// time constant, the measurement delay, the turbulence intensity (with a gust stream per draw)
// and the initial-state offsets. They are drawn by the same Latin hypercube after the other
// keys, so adding them leaves every other draw as it was; they switch their term on in the
// setups and reach the simulation; a value the setup cannot run is refused with its key.
#include <gtest/gtest.h>

#include <set>

#include "core/controllers/any_controller.hpp"
#include "core/gain_set.hpp"
#include "core/simulation.hpp"
#include "same_run.hpp"
#include "tuner/evaluation/case_set.hpp"
#include "tuner/jobs/job.hpp"

namespace quadtune {
namespace {

std::string job(const std::string& uncertainty, const std::string& scenario = "plant = \"perturbed\"\n") {
  return "seed = 5\n[controller]\nkind = \"pc\"\n[task]\nkind = \"p2p\"\ntraj = \"T\"\n"
         "[budget]\nmax_evaluations = 100\n[[scenarios]]\nlabel = \"heavy\"\n" + scenario +
         "[uncertainty]\nsamples = 6\nseed = 11\n" + uncertainty;
}

const char* kOld =
    "m = { dist = \"uniform\", rel = 0.25 }\nwind_x = { dist = \"uniform\", range = [-1, 1] }\n";
const char* kNew =
    "rotor_time_constant = { dist = \"uniform\", range = [0.01, 0.03] }\n"
    "measurement_delay = { dist = \"list\", values = [0.005, 0.01, 0.02] }\n"
    "turbulence = { dist = \"uniform\", range = [1, 4] }\n"
    "initial_x = { dist = \"uniform\", range = [-0.2, 0.2] }\n"
    "initial_y = { dist = \"uniform\", range = [-0.1, 0.1] }\n"
    "initial_z = { dist = \"uniform\", range = [0, 0.3] }\n"
    "initial_phi = { dist = \"normal\", mean = 0, sd = 0.03 }\n"
    "initial_theta = { dist = \"normal\", sd = 0.03 }\n"
    "initial_psi = { dist = \"list\", values = [-0.1, 0.1] }\n";

// Mild enough that the paper's PC gains still fly (the values above make them diverge).
const char* kMild =
    "rotor_time_constant = { dist = \"uniform\", range = [0.002, 0.004] }\n"
    "measurement_delay = { dist = \"list\", values = [0.001, 0.002] }\n"
    "turbulence = { dist = \"uniform\", range = [1, 3] }\n"
    "initial_x = { dist = \"uniform\", range = [-0.05, 0.05] }\n"
    "initial_phi = { dist = \"normal\", mean = 0, sd = 0.01 }\n";

JobSpec parse(const std::string& text) { return parse_job_text(text, "u.toml", "."); }

std::string error_of(const std::string& text) {
  try {
    (void)parse(text);
  } catch (const JobError& e) {
    return e.what();
  }
  return "";
}

TEST(UncertaintyEffects, EachNewKeyIsDrawnWithinItsSupportAndSwitchesItsTermOn) {
  const JobSpec j = parse(job(kNew));
  const CaseSet cs = CaseSet::for_tuning(j);
  ASSERT_EQ(cs.size(), 6u);
  const SimSetup& setup = cs.setup(0);
  EXPECT_TRUE(setup.terms.rotor_lag);
  EXPECT_TRUE(setup.terms.delay);
  EXPECT_TRUE(setup.terms.turbulence);
  std::set<double> tau, w20, x0, phi0;
  std::set<std::uint64_t> gusts;
  for (const ScenarioCase& c : cs.cases()) {
    const PlantSample& s = c.sample;
    EXPECT_FALSE(setup.validate_sample(s));
    EXPECT_GE(s.rotor_time_constant, 0.01);
    EXPECT_LE(s.rotor_time_constant, 0.03);
    EXPECT_TRUE(s.measurement_delay == 0.005 || s.measurement_delay == 0.01 ||
                s.measurement_delay == 0.02);
    EXPECT_GE(s.turbulence_w20, 1.0);
    EXPECT_LE(s.turbulence_w20, 4.0);
    EXPECT_GE(s.initial_position_offset[0], -0.2);
    EXPECT_LE(s.initial_position_offset[0], 0.2);
    EXPECT_GE(s.initial_position_offset[2], 0.0);
    EXPECT_LE(std::abs(s.initial_attitude_offset[0]), 0.09 + 1e-15);
    EXPECT_LE(std::abs(s.initial_attitude_offset[1]), 0.09 + 1e-15);
    EXPECT_EQ(std::abs(s.initial_attitude_offset[2]), 0.1);
    EXPECT_EQ(s.truth.m, 1.2 * QuadParams{}.m);  // the preset's factor: m is not drawn
    tau.insert(s.rotor_time_constant);
    w20.insert(s.turbulence_w20);
    x0.insert(s.initial_position_offset[0]);
    phi0.insert(s.initial_attitude_offset[0]);
    gusts.insert(s.turbulence_seed);
  }
  // Stratified: six draws, six different values (and a gust stream each).
  EXPECT_EQ(tau.size(), 6u);
  EXPECT_EQ(w20.size(), 6u);
  EXPECT_EQ(x0.size(), 6u);
  EXPECT_EQ(phi0.size(), 6u);
  EXPECT_EQ(gusts.size(), 6u);
}

TEST(UncertaintyEffects, TheDrawsAreAFunctionOfTheSetsSeedAlone) {
  const CaseSet a = CaseSet::for_tuning(parse(job(kNew)));
  std::string other = job(kNew);
  other.replace(other.find("seed = 5"), 8, "seed = 9");  // the optimizer's seed
  const CaseSet b = CaseSet::for_tuning(parse(other));
  for (std::size_t i = 0; i < a.size(); ++i) {
    const PlantSample &x = a.cases()[i].sample, &y = b.cases()[i].sample;
    EXPECT_EQ(x.rotor_time_constant, y.rotor_time_constant);
    EXPECT_EQ(x.measurement_delay, y.measurement_delay);
    EXPECT_EQ(x.turbulence_w20, y.turbulence_w20);
    EXPECT_EQ(x.turbulence_seed, y.turbulence_seed);
    EXPECT_EQ(x.initial_position_offset, y.initial_position_offset);
    EXPECT_EQ(x.initial_attitude_offset, y.initial_attitude_offset);
  }
  std::string reseeded = job(kNew);
  reseeded.replace(reseeded.find("seed = 11"), 9, "seed = 12");
  const CaseSet c = CaseSet::for_tuning(parse(reseeded));
  EXPECT_NE(a.cases()[0].sample.rotor_time_constant, c.cases()[0].sample.rotor_time_constant);
  EXPECT_NE(a.cases()[0].sample.turbulence_seed, c.cases()[0].sample.turbulence_seed);
  // The held-out validation draws meet other gusts than the tuning draws.
  const JobSpec j = parse(job(kNew));
  const CaseSet held = CaseSet::for_validation(j, 12, j.uncertainty.seed + 1);
  std::set<std::uint64_t> tuning_gusts;
  for (const ScenarioCase& t : a.cases()) tuning_gusts.insert(t.sample.turbulence_seed);
  for (const ScenarioCase& v : held.cases()) EXPECT_EQ(tuning_gusts.count(v.sample.turbulence_seed), 0u);
  EXPECT_TRUE(held.setup(0).terms.rotor_lag);
}

TEST(UncertaintyEffects, AddingTheNewKeysLeavesTheOtherDrawsUnchanged) {
  const CaseSet old_set = CaseSet::for_tuning(parse(job(kOld)));
  const CaseSet both = CaseSet::for_tuning(parse(job(std::string(kOld) + kNew)));
  ASSERT_EQ(old_set.size(), both.size());
  for (std::size_t i = 0; i < old_set.size(); ++i) {
    EXPECT_EQ(old_set.cases()[i].sample.truth.m, both.cases()[i].sample.truth.m);
    EXPECT_EQ(old_set.cases()[i].sample.wind_I, both.cases()[i].sample.wind_I);
    EXPECT_EQ(old_set.cases()[i].sample.noise_seed, both.cases()[i].sample.noise_seed);
  }
  // Without the new keys nothing of theirs changes: the scenario's switches and gust seed.
  const JobSpec j = parse(job(kOld));
  const SimSetup plain = j.scenarios[0].scenario.setup();
  EXPECT_EQ(old_set.setup(0).terms.rotor_lag, plain.terms.rotor_lag);
  EXPECT_EQ(old_set.setup(0).terms.delay, plain.terms.delay);
  EXPECT_EQ(old_set.setup(0).terms.turbulence, plain.terms.turbulence);
  for (const ScenarioCase& c : old_set.cases()) {
    EXPECT_EQ(c.sample.turbulence_seed, j.scenarios[0].scenario.sample().turbulence_seed);
    EXPECT_EQ(c.sample.rotor_time_constant, 0.0);
    EXPECT_EQ(c.sample.initial_position_offset, Vec3::Zero());
  }
}

TEST(UncertaintyEffects, EachNewKeyHasAColumnOfItsOwn) {
  // initial_x drawn alone, or with every other key: the same values.
  const CaseSet alone = CaseSet::for_tuning(parse(job("initial_x = { dist = \"uniform\", range = [-0.2, 0.2] }\n")));
  const CaseSet all = CaseSet::for_tuning(parse(job(std::string(kOld) + kNew)));
  for (std::size_t i = 0; i < alone.size(); ++i)
    EXPECT_EQ(alone.cases()[i].sample.initial_position_offset[0],
              all.cases()[i].sample.initial_position_offset[0]);
}

TEST(UncertaintyEffects, ADrawRunsExactlyAsTheScenarioWithItsValuesWritten) {
  const JobSpec j = parse(job(kMild));
  const CaseSet cs = CaseSet::for_tuning(j);
  const GainSet g = paper_gains(ControllerKind::PC);
  std::set<double> costs;
  for (std::size_t i : {0u, 3u}) {
    const ScenarioCase& c = cs.cases()[i];
    Scenario s = j.scenarios[0].scenario;
    s.rotor_time_constant = c.sample.rotor_time_constant;
    s.measurement_delay = c.sample.measurement_delay;
    s.turbulence_w20 = c.sample.turbulence_w20;
    s.turbulence_seed = c.sample.turbulence_seed;
    s.seed = c.sample.noise_seed;
    s.initial_position_offset = c.sample.initial_position_offset;
    s.initial_attitude_offset = c.sample.initial_attitude_offset;
    const SimSetup setup = s.setup();
    const AnyController k = make_controller(g, ControllerContext{setup.nominal, setup.controller});
    const RunSummary drawn = simulate(*c.setup, c.sample, k);
    testing::expect_same_run(drawn, simulate(setup, s.sample(), k));
    costs.insert(drawn.objective);
    EXPECT_FALSE(drawn.diverged) << drawn.sentence;
  }
  EXPECT_EQ(costs.size(), 2u);  // and the draws differ in the run
}

TEST(UncertaintyEffects, AValueTheSetupCannotRunIsRefusedWithItsKey) {
  // A normal around a small time constant reaches below zero.
  const std::string neg = error_of(job("rotor_time_constant = { dist = \"normal\", mean = 0.02, sd = 0.01 }\n"));
  EXPECT_NE(neg.find("u.toml: uncertainty.rotor_time_constant = normal(mean 0.02, sd 0.01"), std::string::npos) << neg;
  EXPECT_NE(neg.find("reaches -0.01"), std::string::npos) << neg;
  EXPECT_NE(neg.find("must be"), std::string::npos) << neg;
  EXPECT_NE(neg.find("scenario 'heavy'"), std::string::npos) << neg;
  // Positive but faster than the step.
  const std::string fast = error_of(job("rotor_time_constant = { dist = \"uniform\", range = [0.0005, 0.01] }\n"));
  EXPECT_NE(fast.find("reaches 0.0005"), std::string::npos) << fast;
  EXPECT_NE(fast.find(">= the step"), std::string::npos) << fast;
  const std::string late = error_of(job("measurement_delay = { dist = \"uniform\", range = [0, 0.2] }\n"));
  EXPECT_NE(late.find("uncertainty.measurement_delay"), std::string::npos) << late;
  EXPECT_NE(late.find("reaches 0.2"), std::string::npos) << late;
  EXPECT_NE(late.find("[0, 0.1] s"), std::string::npos) << late;
  const std::string calm = error_of(job("turbulence = { dist = \"list\", values = [-1, 2] }\n"));
  EXPECT_NE(calm.find("uncertainty.turbulence"), std::string::npos) << calm;
  EXPECT_NE(calm.find("reaches -1"), std::string::npos) << calm;
  const std::string tilt = error_of(job("initial_theta = { dist = \"uniform\", range = [-2, 0] }\n"));
  EXPECT_NE(tilt.find("uncertainty.initial_theta"), std::string::npos) << tilt;
  EXPECT_NE(tilt.find("(-pi/2, pi/2)"), std::string::npos) << tilt;
  // Turbulence needs drag, as the wind does.
  const std::string drag = error_of(job("turbulence = { dist = \"uniform\", range = [1, 2] }\n",
                                        "plant = \"nominal\"\n"));
  EXPECT_NE(drag.find("uncertainty.turbulence"), std::string::npos) << drag;
  EXPECT_NE(drag.find("drag = true"), std::string::npos) << drag;
  // Their nominal is 0: the relative forms are refused, and a mean goes with an absolute sd.
  const std::string rel = error_of(job("measurement_delay = { dist = \"uniform\", rel = 0.1 }\n"));
  EXPECT_NE(rel.find("uncertainty.measurement_delay.rel"), std::string::npos) << rel;
  EXPECT_NE(rel.find("range"), std::string::npos) << rel;
  const std::string mean = error_of(job("m = { dist = \"normal\", rel_sd = 0.1, mean = 0.3 }\n"));
  EXPECT_NE(mean.find("uncertainty.m.mean"), std::string::npos) << mean;
  // An absolute normal with a mean is fine elsewhere too.
  EXPECT_EQ(error_of(job("m = { dist = \"normal\", mean = 0.3, sd = 0.01 }\n")), "");
}

TEST(UncertaintyEffects, EveryDrawGoesThroughTheSetupsSampleCheck) {
  // A set built by hand (no parse-time support check): the draw names its key.
  const JobSpec j = parse(job(kNew));
  UncertaintySet u = j.uncertainty;
  const CaseSet cs = CaseSet::for_tuning(j);
  const SimSetup& setup = cs.setup(0);
  const PlantSample base = j.scenarios[0].scenario.sample();
  const DisturbanceTerms own = j.scenarios[0].scenario.terms();
  std::vector<double> row(u.parameters.size(), 0.0);
  row[0] = 0.02;    // rotor_time_constant
  row[1] = 0.5;     // measurement_delay: too long
  row[2] = 2.0;     // turbulence
  const PlantSample drawn = u.apply(base, row, 11, 1, 3);
  const auto e = u.check_draw(setup, own, base, drawn, row, 3);
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("uncertainty.measurement_delay = 0.5 (draw 4)"), std::string::npos) << *e;
  row[1] = 0.01;
  EXPECT_FALSE(u.check_draw(setup, own, base, u.apply(base, row, 11, 1, 3), row, 3));
}

}  // namespace
}  // namespace quadtune
