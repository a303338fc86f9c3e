// Job files read in-process (parse_job_text, load_job_file): what each key does, in which order
// the task profile and its overrides apply, and that every bad input stops with the file, the
// line and the key path the user wrote (docs/jobs.md). Behaviour only: the readers behind it
// may change. A test of a message that is garbled today states the correct text and is
// skipped until the schema-driven reader lands.
#include "tuner/jobs/job.hpp"

#include <regex>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/gain_set.hpp"
#include "test_support.hpp"

namespace quadtune {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;

constexpr const char* kOrigin = "jobs/job.toml";

// The smallest valid job: a controller and a budget.
const std::string kController = "[controller]\nkind = \"pc\"\n";
const std::string kBudget = "[budget]\nmax_generations = 1\n";

JobSpec parse(const std::string& text, const std::filesystem::path& base_dir = ".") {
  return parse_job_text(text, kOrigin, base_dir);
}

/// The JobError's message, or "" when the text parses.
std::string error_of(const std::string& text, const std::filesystem::path& base_dir = ".") {
  try {
    (void)parse(text, base_dir);
  } catch (const JobError& e) {
    return e.what();
  }
  return "";
}

/// 1-based line of the first line of `text` that contains `needle` (0 when none does).
int line_of(const std::string& text, const std::string& needle) {
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n)
    if (line.find(needle) != std::string::npos) return n;
  return 0;
}

struct Located {
  int line = 0;     ///< 0 when the message has no line
  std::string key;  ///< the key path, e.g. "task.waypoints[1].pos"
  std::string problem;
};

/// Splits "<origin>:<line>:<column>: <key>: <problem>" (or "<origin>: <key>: <problem>").
Located locate(const std::string& message) {
  static const std::regex with_line(R"(^jobs/job\.toml:(\d+):\d+: ([^:]*): (.*)$)");
  static const std::regex without_line(R"(^jobs/job\.toml: ([^:]*): (.*)$)");
  std::smatch m;
  Located l;
  if (std::regex_match(message, m, with_line)) {
    l.line = std::stoi(m[1]);
    l.key = m[2];
    l.problem = m[3];
  } else if (std::regex_match(message, m, without_line)) {
    l.key = m[1];
    l.problem = m[2];
  } else {
    l.problem = message;
  }
  return l;
}

/// Expects `text` to be refused at the line holding `at` (the line of a key or of a table
/// header), naming `key` (a regex, so that "scenarios" and "scenarios[0]" both fit where the
/// entry is not the point) and saying `what`.
void expect_refused(const std::string& text, const std::string& at, const std::string& key,
                    const std::string& what) {
  const std::string message = error_of(text);
  ASSERT_FALSE(message.empty()) << "accepted:\n" << text;
  const Located l = locate(message);
  EXPECT_EQ(l.line, line_of(text, at)) << message;
  EXPECT_THAT(l.key, MatchesRegex(key)) << message;
  EXPECT_THAT(l.problem, HasSubstr(what)) << message;
}

// --- what the keys do --------------------------------------------------------------------

TEST(JobFile, TheSmallestJobGetsTheDocumentedDefaults) {
  const JobSpec j = parse(kController + kBudget);
  EXPECT_EQ(j.name, "job");  // the file's stem
  EXPECT_EQ(j.seed, 1u);
  EXPECT_EQ(j.output, std::filesystem::path("runs") / "job");
  EXPECT_EQ(j.checkpoint_seconds, 2.0);  // and after the first batch, and at a stop
  EXPECT_EQ(j.checkpoint_every, 0);      // by time alone
  EXPECT_EQ(j.algorithm, "auto");
  EXPECT_EQ(j.controller, ControllerKind::PC);
  EXPECT_EQ(j.base_gains_source, "paper");
  ASSERT_EQ(j.scenarios.size(), 1u);
  EXPECT_EQ(j.scenarios[0].label, "nominal");
  EXPECT_EQ(j.scenarios[0].weight, 1.0);
  EXPECT_EQ(j.scenarios[0].scenario.plant, PlantCase::Nominal);
  // Every gain is free, in [g0 / 10, 10 g0], on a log scale.
  const GainSet paper = paper_gains(ControllerKind::PC);
  EXPECT_EQ(j.space.names, paper.names);
  for (int i = 0; i < j.space.dim(); ++i) {
    EXPECT_DOUBLE_EQ(j.space.lower[i], paper.values[i] / 10.0) << j.space.names[i];
    EXPECT_DOUBLE_EQ(j.space.upper[i], paper.values[i] * 10.0) << j.space.names[i];
    EXPECT_EQ(j.space.scales[static_cast<size_t>(i)], Scale::Log) << j.space.names[i];
  }
}

TEST(JobFile, TopLevelKeysAreRead) {
  const JobSpec j = parse("name = \"n\"\nseed = 42\noutput = \"o/p\"\ncheckpoint_every = 3\n"
                          "checkpoint_seconds = 0.5\n" + kController + kBudget);
  EXPECT_EQ(j.name, "n");
  EXPECT_EQ(j.seed, 42u);
  EXPECT_EQ(j.output, std::filesystem::path("o/p"));
  EXPECT_EQ(j.checkpoint_every, 3);
  EXPECT_EQ(j.checkpoint_seconds, 0.5);
  EXPECT_EQ(parse("name = \"n\"\n" + kController + kBudget).output, std::filesystem::path("runs") / "n");
}

TEST(JobFile, SeedsExpandIntoOneScenarioPerSeedWithTheEntrysWeightAndLabel) {
  const JobSpec j = parse(kController + kBudget +
                          "[[scenarios]]\nlabel = \"heavy\"\nplant = \"perturbed\"\nseeds = [3, 1, 2]\n"
                          "weight = 2.5\n"
                          "[[scenarios]]\nseed = 9\n"
                          "[[scenarios]]\nplant = \"perturbed\"\n");
  ASSERT_EQ(j.scenarios.size(), 5u);
  const char* labels[] = {"heavy seed 3", "heavy seed 1", "heavy seed 2", "nominal", "perturbed"};
  const std::uint64_t seeds[] = {3, 1, 2, 9, 1};
  const double weights[] = {2.5, 2.5, 2.5, 1.0, 1.0};
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(j.scenarios[i].label, labels[i]);
    EXPECT_EQ(j.scenarios[i].scenario.seed, seeds[i]) << labels[i];
    EXPECT_EQ(j.scenarios[i].weight, weights[i]) << labels[i];
  }
  EXPECT_EQ(j.scenarios[0].scenario.plant, PlantCase::Perturbed);
  EXPECT_EQ(j.scenarios[3].scenario.plant, PlantCase::Nominal);
}

TEST(JobFile, EachScenarioCopiesTaskCostAndSimulation) {
  const JobSpec j = parse(kController + kBudget +
                          "[task]\nkind = \"helix\"\n[cost]\nw_tracking = 3\n"
                          "[simulation]\nintegrator = \"rk4\"\nstep = 0.002\n"
                          "[[scenarios]]\nactuator = \"clipped\"\n[[scenarios]]\n");
  ASSERT_EQ(j.scenarios.size(), 2u);
  for (const JobScenario& s : j.scenarios) {
    EXPECT_EQ(s.scenario.task.kind, TaskKind::Helix);
    EXPECT_EQ(s.scenario.cost.w_tracking, 3.0);
    EXPECT_EQ(s.scenario.method, IntegratorMethod::RK4);
    EXPECT_EQ(s.scenario.step, 0.002);
  }
  EXPECT_EQ(j.scenarios[0].scenario.actuator, ActuatorMode::Clipped);
  EXPECT_EQ(j.scenarios[1].scenario.actuator, ActuatorMode::Ideal);
}

TEST(JobFile, TheProfileAppliesFirstAndYawOrFeedforwardOverrideItWhereverTheyAreWritten) {
  const JobSpec paper = parse(kController + kBudget + "[task]\nprofile = \"paper\"\n");
  EXPECT_EQ(paper.scenarios[0].scenario.task.yaw, YawMode::Steps);
  EXPECT_EQ(paper.scenarios[0].scenario.feedforward, FeedForward::None);
  const JobSpec fallback = parse(kController + kBudget);
  EXPECT_EQ(fallback.scenarios[0].scenario.task.yaw, YawMode::Shaped);
  EXPECT_EQ(fallback.scenarios[0].scenario.feedforward, FeedForward::Full);
  // The overrides come before the profile in the file and still win.
  const JobSpec overridden = parse(kController + kBudget +
                                   "[task]\nyaw = \"shaped\"\nfeedforward = \"full\"\nprofile = \"paper\"\n");
  EXPECT_EQ(overridden.scenarios[0].scenario.task.yaw, YawMode::Shaped);
  EXPECT_EQ(overridden.scenarios[0].scenario.feedforward, FeedForward::Full);
  const JobSpec one = parse(kController + kBudget + "[task]\nprofile = \"paper\"\nyaw = \"shaped\"\n");
  EXPECT_EQ(one.scenarios[0].scenario.task.yaw, YawMode::Shaped);
  EXPECT_EQ(one.scenarios[0].scenario.feedforward, FeedForward::None);  // still the profile's
}

TEST(JobFile, WaypointsBecomeThePlanWithZeroVelocityAndAccelerationUnlessGiven) {
  const JobSpec j = parse(kController + kBudget +
                          "[task]\nwaypoints = [\n"
                          "  { t = 0.0, pos = [0, 0, 0, 0] },\n"
                          "  { t = 4.0, pos = [1, 2, 3, 0.5], vel = [0.1, 0, 0, 0], acc = [0, 0.2, 0, 0] },\n"
                          "]\n");
  const auto& plan = j.scenarios[0].scenario.waypoints;
  ASSERT_TRUE(plan.has_value());
  ASSERT_EQ(plan->waypoints.size(), 2u);
  EXPECT_EQ(plan->waypoints[0].t, 0.0);
  EXPECT_EQ(plan->waypoints[0].vel, Eigen::Vector4d::Zero());
  EXPECT_EQ(plan->waypoints[0].acc, Eigen::Vector4d::Zero());
  EXPECT_EQ(plan->waypoints[1].t, 4.0);
  EXPECT_EQ(plan->waypoints[1].pos, Eigen::Vector4d(1, 2, 3, 0.5));
  EXPECT_EQ(plan->waypoints[1].vel, Eigen::Vector4d(0.1, 0, 0, 0));
  EXPECT_EQ(plan->waypoints[1].acc, Eigen::Vector4d(0, 0.2, 0, 0));
  EXPECT_FALSE(parse(kController + kBudget).scenarios[0].scenario.waypoints.has_value());
}

TEST(JobFile, FreeGainsBoundsFactorScaleAndExplicitBounds) {
  const GainSet paper = paper_gains(ControllerKind::PC);
  const std::string a = paper.names[0], b = paper.names[1];
  const JobSpec j = parse("[controller]\nkind = \"pc\"\nfree = [\"" + b + "\", \"" + a +
                          "\"]\nbounds_factor = 2\nscale = \"linear\"\n[controller.bounds]\n" + a +
                          " = [0.5, 7]\n" + kBudget);
  ASSERT_EQ(j.space.names, (std::vector<std::string>{b, a}));  // in the order written
  EXPECT_DOUBLE_EQ(j.space.lower[0], paper.values[1] / 2.0);
  EXPECT_DOUBLE_EQ(j.space.upper[0], paper.values[1] * 2.0);
  EXPECT_EQ(j.space.lower[1], 0.5);
  EXPECT_EQ(j.space.upper[1], 7.0);
  EXPECT_EQ(j.space.scales, (std::vector<Scale>{Scale::Linear, Scale::Linear}));
  // The fixed gains keep their base values; gains_at replaces only the free ones.
  Eigen::VectorXd x(2);
  x << 11.0, 12.0;
  const GainSet g = j.gains_at(x);
  EXPECT_EQ(g.values[0], 12.0);
  EXPECT_EQ(g.values[1], 11.0);
  for (Eigen::Index i = 2; i < g.values.size(); ++i) EXPECT_EQ(g.values[i], paper.values[i]);
  // A zero lower bound on a log-scaled gain makes that gain linear.
  const JobSpec z = parse("[controller]\nkind = \"pc\"\nfree = [\"" + a + "\"]\n[controller.bounds]\n" +
                          a + " = [0, 7]\n" + kBudget);
  EXPECT_EQ(z.space.scales, (std::vector<Scale>{Scale::Linear}));
}

TEST(JobFile, AZeroBaseGainGetsLinearBoundsZeroToOneUnlessGiven) {
  testing::TempDir dir("job-test");
  GainSet g = paper_gains(ControllerKind::PC);
  g.values[0] = 0.0;
  write_gain_set(dir / "zero.json", g);
  const std::string zero = g.names[0];
  const JobSpec j = parse("[controller]\nkind = \"pc\"\nbase_gains = \"zero.json\"\n" + kBudget, dir.path());
  EXPECT_EQ(j.base_gains.values[0], 0.0);
  EXPECT_EQ(j.space.lower[0], 0.0);
  EXPECT_EQ(j.space.upper[0], 1.0);
  EXPECT_EQ(j.space.scales[0], Scale::Linear);
  EXPECT_EQ(j.space.scales[1], Scale::Log);  // the others as usual
  const JobSpec given = parse("[controller]\nkind = \"pc\"\nbase_gains = \"zero.json\"\n"
                              "[controller.bounds]\n" + zero + " = [0, 5]\n" + kBudget, dir.path());
  EXPECT_EQ(given.space.upper[0], 5.0);
  EXPECT_EQ(given.space.scales[0], Scale::Linear);
}

TEST(JobFile, BaseGainsFromAFileRelativeToTheJobsFolder) {
  testing::TempDir dir("job-test");
  GainSet g = paper_gains(ControllerKind::WC);
  write_gain_set(dir / "gains" / "wc.json", g);
  const JobSpec j = parse("[controller]\nkind = \"wc\"\nbase_gains = \"gains/wc.json\"\n" + kBudget, dir.path());
  EXPECT_EQ(j.controller, ControllerKind::WC);
  EXPECT_EQ(j.base_gains.values, g.values);
  EXPECT_EQ(j.base_gains_source, (dir / "gains" / "wc.json").lexically_normal().string());
}

TEST(JobFile, AnNloptAlgorithmIsMatchedWithoutCaseAndGetsItsOptions) {
  const JobSpec j = parse(kController + kBudget + "[optimizer]\nalgorithm = \"ln_sbplx\"\nxtol_rel = 1e-4\n");
  EXPECT_EQ(j.algorithm, "LN_SBPLX");
  EXPECT_EQ(j.optimizer.nlopt.xtol_rel, 1e-4);
  EXPECT_EQ(parse(kController + kBudget + "[optimizer]\nalgorithm = \"cuckoo\"\nnests = 8\n").optimizer.cuckoo.nests, 8);
}

TEST(JobFile, LoadJobFileKeepsTheExactTextAndReadsRelativePathsFromItsFolder) {
  testing::TempDir dir("job-test");
  write_gain_set(dir / "pc.json", paper_gains(ControllerKind::PC));
  const std::string text = "# a comment\n[controller]\nkind = \"pc\"\nbase_gains = \"pc.json\"\n" + kBudget;
  testing::write_file(dir / "mine.toml", text);
  const JobFile jf = load_job_file(dir / "mine.toml");
  EXPECT_EQ(jf.text, text);
  EXPECT_EQ(jf.spec.name, "mine");
  EXPECT_EQ(jf.spec.file, dir / "mine.toml");

  try {
    (void)load_job_file(dir / "missing.toml");
    ADD_FAILURE() << "a missing file was read";
  } catch (const JobError& e) {
    EXPECT_THAT(e.what(), HasSubstr((dir / "missing.toml").string() + ": cannot read the job file"));
  }
}

// --- what is refused, and where ----------------------------------------------------------

TEST(JobFileErrors, ATomlSyntaxErrorNamesItsLine) {
  const std::string text = kController + "name = = 1\n" + kBudget;
  const std::string e = error_of(text);
  EXPECT_THAT(e, ::testing::StartsWith("jobs/job.toml:" + std::to_string(line_of(text, "name = = 1")) + ":"));
  EXPECT_THAT(e, HasSubstr("TOML syntax error"));
}

TEST(JobFileErrors, UnknownKeysAreRefusedInEveryTable) {
  struct Case { std::string text, at, key; };
  const std::vector<Case> cases = {
      {"colour = 1\n" + kController + kBudget, "colour", "colour"},
      {"[vehicle]\nmass = 1\n" + kController + kBudget, "mass", "vehicle\\.mass"},
      {"[controller]\nkind = \"pc\"\ngain = 1\n" + kBudget, "gain", "controller\\.gain"},
      {kController + "[controller.options]\ntilt = 1\n" + kBudget, "tilt", "controller\\.options\\.tilt"},
      {kController + "[controller.bounds]\nnot_a_gain = [0, 1]\n" + kBudget, "not_a_gain",
       "controller\\.bounds\\.not_a_gain"},
      {kController + kBudget + "[task]\nshape = \"x\"\n", "shape", "task\\.shape"},
      {kController + kBudget + "[task]\nwaypoints = [{ t = 0.0, pos = [0, 0, 0, 0], jerk = 1 }]\n",
       "jerk", "task\\.waypoints\\[0\\]\\.jerk"},
      {kController + kBudget + "[cost]\nw = 1\n", "w = 1", "cost\\.w"},
      {kController + kBudget + "[simulation]\ndt = 1\n", "dt", "simulation\\.dt"},
      {kController + kBudget + "[[scenarios]]\nwindy = 1\n", "windy", "scenarios(\\[0\\])?\\.windy"},
      {kController + kBudget + "[optimizer]\nnest = 1\n", "nest", "optimizer\\.nest"},
      {kController + "[budget]\nmax_generations = 1\nmax_time = 1\n", "max_time", "budget\\.max_time"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    expect_refused(c.text, c.at, c.key, "unknown key");
  }
}

TEST(JobFileErrors, WrongTypesNameTheKeyAndTheTypeGiven) {
  struct Case { std::string text, at, key, what; };
  const std::vector<Case> cases = {
      {"name = 3\n" + kController + kBudget, "name", "name", "expected a string, got an integer"},
      {"seed = 1.5\n" + kController + kBudget, "seed", "seed", "expected an integer, got a number"},
      {"vehicle = 3\n" + kController + kBudget, "vehicle", "vehicle", "expected a table"},
      {"[vehicle]\nm = \"heavy\"\n" + kController + kBudget, "heavy", "vehicle\\.m",
       "expected a number, got a string"},
      {"[vehicle]\nm = inf\n" + kController + kBudget, "inf", "vehicle\\.m", "expected a finite number"},
      {"[controller]\nkind = \"pc\"\nfree = \"kp\"\n" + kBudget, "free", "controller\\.free",
       "expected an array"},
      {kController + "[controller.options]\ntilt_limit = 1\n" + kBudget, "tilt_limit",
       "controller\\.options\\.tilt_limit", "expected true or false"},
      {"scenarios = [1]\n" + kController + kBudget, "scenarios = [1]", "scenarios",
       "expected [[scenarios]] tables"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    expect_refused(c.text, c.at, c.key, c.what);
  }
}

TEST(JobFileErrors, EveryEnumNamesTheValueAndWhatIsOffered) {
  struct Case { std::string text, at, key, what; };
  const std::vector<Case> cases = {
      {"[controller]\nkind = \"xc\"\n" + kBudget, "xc", "controller\\.kind",
       "\"xc\" is not valid; expected \"pc\", \"wc\", \"mc\", \"sc\" or \"px4\""},
      {"[controller]\nkind = \"pc\"\nscale = \"cubic\"\n" + kBudget, "cubic", "controller\\.scale",
       "expected \"log\" or \"linear\""},
      {kController + kBudget + "[task]\nkind = \"loop\"\n", "loop", "task\\.kind", "\"p2p\" or \"helix\""},
      {kController + kBudget + "[task]\ntraj = \"X\"\n", "traj", "task\\.traj", "\"NT\" or \"T\""},
      {kController + kBudget + "[task]\nprofile = \"fast\"\n", "fast", "task\\.profile", "\"default\" or \"paper\""},
      {kController + kBudget + "[task]\nyaw = \"spin\"\n", "spin", "task\\.yaw", "\"shaped\" or \"steps\""},
      {kController + kBudget + "[task]\nfeedforward = \"half\"\n", "half", "task\\.feedforward",
       "\"full\" or \"none\""},
      {kController + kBudget + "[cost]\nelectrical = \"x\"\n", "electrical", "cost\\.electrical",
       "\"absolute\" or \"above_hover\""},
      {kController + kBudget + "[cost]\nobjective = \"J\"\n", "objective", "cost\\.objective", "\"L\" or \"L_rms\""},
      {kController + kBudget + "[simulation]\nintegrator = \"euler\"\n", "euler", "simulation\\.integrator",
       "\"bs3\", \"rk4\" or \"dp45\""},
      {kController + kBudget + "[[scenarios]]\nplant = \"heavy\"\n", "heavy", "scenarios(\\[0\\])?\\.plant",
       "\"nominal\" or \"perturbed\""},
      {kController + kBudget + "[[scenarios]]\nactuator = \"x\"\n", "actuator", "scenarios(\\[0\\])?\\.actuator",
       "\"ideal\" or \"clipped\""},
      {kController + kBudget + "[optimizer]\nalgorithm = \"GA\"\n", "GA", "optimizer\\.algorithm",
       "\"GA\" is not offered; expected one of auto, csa, "},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    expect_refused(c.text, c.at, c.key, c.what);
  }
}

TEST(JobFileErrors, ValuesOutOfRangeAtTheTopLevel) {
  expect_refused("seed = -1\n" + kController + kBudget, "seed", "seed = -1", "must be at least 0");
  expect_refused("checkpoint_every = -1\n" + kController + kBudget, "checkpoint_every",
                 "checkpoint_every = -1", "must be at least 0");
  expect_refused("checkpoint_seconds = -0.5\n" + kController + kBudget, "checkpoint_seconds",
                 "checkpoint_seconds = -0.5", "must be finite and >= 0");
}

TEST(JobFileErrors, MissingTablesAreNamed) {
  const Located c = locate(error_of(kBudget));
  EXPECT_EQ(c.key, "controller");
  EXPECT_THAT(c.problem, HasSubstr("missing table [controller]"));
  const Located b = locate(error_of(kController));
  EXPECT_EQ(b.key, "budget");
  EXPECT_THAT(b.problem, HasSubstr("missing table [budget]"));
  // A missing kind is reported at its table.
  const std::string text = "[controller]\nfree = [\"kp\"]\n" + kBudget;
  expect_refused(text, "[controller]", "controller\\.kind", "missing");
}

TEST(JobFileErrors, ControllerKeys) {
  const GainSet paper = paper_gains(ControllerKind::PC);
  const std::string a = paper.names[0];
  const std::string head = "[controller]\nkind = \"pc\"\n";
  expect_refused(head + "free = [\"nope\"]\n" + kBudget, "nope", "controller\\.free",
                 "\"nope\" is not a gain of pc; expected one of ");
  expect_refused(head + "free = [\"" + a + "\", \"" + a + "\"]\n" + kBudget, "free", "controller\\.free",
                 "is listed twice");
  expect_refused(head + "free = []\n" + kBudget, "free", "controller\\.free", "expected at least one gain name");
  expect_refused(head + "free = [1]\n" + kBudget, "free", "controller\\.free", "expected an array of gain names");
  expect_refused(head + "bounds_factor = 1\n" + kBudget, "bounds_factor", "controller\\.bounds_factor = 1",
                 "must be finite and > 1");
  expect_refused(head + "[controller.bounds]\n" + a + " = [1]\n" + kBudget, a + " = ",
                 "controller\\.bounds\\." + a, "expected [lower, upper], two numbers");
  expect_refused(head + "[controller.bounds]\n" + a + " = [2, 1]\n" + kBudget, a + " = ",
                 "controller\\.bounds\\." + a, "lower bound 2 is not below upper bound 1");
  expect_refused(head + "[controller.bounds]\n" + a + " = [-1, 1]\n" + kBudget, a + " = ",
                 "controller\\.bounds\\." + a, "expected lower >= 0");
  expect_refused(head + "base_gains = \"missing.json\"\n" + kBudget, "missing.json", "controller\\.base_gains",
                 "missing.json");
}

TEST(JobFileErrors, BaseGainsOfAnotherController) {
  testing::TempDir dir("job-test");
  write_gain_set(dir / "wc.json", paper_gains(ControllerKind::WC));
  const std::string text = "[controller]\nkind = \"pc\"\nbase_gains = \"wc.json\"\n" + kBudget;
  const std::string message = error_of(text, dir.path());
  const Located l = locate(message);
  EXPECT_EQ(l.line, line_of(text, "base_gains")) << message;
  EXPECT_EQ(l.key, "controller.base_gains") << message;
  EXPECT_THAT(l.problem, HasSubstr("holds gains for wc, not pc")) << message;
}

TEST(JobFileErrors, WaypointErrorsNameTheWaypoint) {
  const std::string head = kController + kBudget + "[task]\n";
  expect_refused(head + "waypoints = [1]\n", "waypoints", "task\\.waypoints\\[0\\]", "expected a table");
  expect_refused(head + "waypoints = [\n  { t = 0.0, pos = [0, 0, 0, 0] },\n  { t = 2.0 },\n]\n",
                 "t = 2.0", "task\\.waypoints\\[1\\]\\.pos", "missing; expected [x, y, z, psi]");
  expect_refused(head + "waypoints = [\n  { pos = [0, 0, 0, 0] },\n]\n", "pos = [0, 0, 0, 0]",
                 "task\\.waypoints\\[0\\]\\.t", "missing");
  expect_refused(head + "waypoints = [\n  { t = 0.0, pos = [0, 0, 0] },\n]\n", "pos = [0, 0, 0]",
                 "task\\.waypoints\\[0\\]\\.pos", "expected four numbers [x, y, z, psi]");
  expect_refused(head + "waypoints = [\n  { t = 1.0, pos = [0, 0, 0, 0] },\n  { t = 2.0, pos = [1, 0, 0, 0] },\n]\n",
                 "waypoints = [", "task\\.waypoints", "the first waypoint must be at t = 0");
}

TEST(JobFileErrors, ScenarioKeysThatWouldChangeNothingOrAreOutOfRange) {
  const std::string head = kController + kBudget + "[[scenarios]]\n";
  const std::string s = "scenarios(\\[0\\])?\\.";
  expect_refused(head + "perturbation_factor = 1.5\n", "perturbation_factor", s + "perturbation_factor",
                 "perturbed plant only");
  expect_refused(head + "noise_variance = 1e-4\n", "noise_variance", s + "noise_variance", "noise = true");
  expect_refused(head + "wind = [1, 0, 0]\n", "wind", s + "wind", "drag = true");
  expect_refused(head + "drag = true\nwind = [1, 0]\n", "wind", s + "wind", "expected an array of three numbers");
  expect_refused(head + "weight = 0\n", "weight", s + "weight = 0", "must be finite and > 0");
  expect_refused(head + "seed = -2\n", "seed", s + "seed = -2", "must be at least 0");
  expect_refused(head + "seeds = []\n", "seeds", s + "seeds", "expected a non-empty array of integers");
  expect_refused(head + "seeds = [1, -1]\n", "seeds", s + "seeds", "expected integers >= 0");
}

TEST(JobFileErrors, OptimizerAndBudgetRanges) {
  // One population is the least a cuckoo search can spend.
  const std::string text = kController + "[optimizer]\nalgorithm = \"csa\"\nnests = 20\n[budget]\nmax_evaluations = 5\n";
  const Located l = locate(error_of(text));
  EXPECT_THAT(l.key, MatchesRegex("budget\\.max_evaluations( = 5)?")) << l.problem;
  EXPECT_THAT(l.problem, HasSubstr("below one population of 20 nests"));
}

// --- messages of the schema-driven reader: the key path as the file writes it, and its line ---
// Before the schema-driven reader these named C++ structs ("vehicle.: params.m = -1"), lost
// the line, or passed.

TEST(JobFileErrorsSchema, AnInvalidVehicleValueNamesItsKeyAndLine) {
  const std::string text = "[vehicle]\nm = -1\n" + kController + kBudget;
  const Located l = locate(error_of(text));
  EXPECT_EQ(l.line, line_of(text, "m = -1"));
  EXPECT_EQ(l.key, "vehicle.m = -1");
}

TEST(JobFileErrorsSchema, AnInvalidControllerOptionNamesItsKeyAndLine) {
  const std::string text = kController + "[controller.options]\ntilt_max = 2\n" + kBudget;
  const Located l = locate(error_of(text));
  EXPECT_EQ(l.line, line_of(text, "tilt_max"));
  EXPECT_EQ(l.key, "controller.options.tilt_max = 2");
}

TEST(JobFileErrorsSchema, AnInvalidCostWeightNamesItsKeyAndLine) {
  const std::string text = kController + kBudget + "[cost]\nw_tracking = -1\n";
  const Located l = locate(error_of(text));
  EXPECT_EQ(l.line, line_of(text, "w_tracking"));
  EXPECT_EQ(l.key, "cost.w_tracking = -1");
}

TEST(JobFileErrorsSchema, AnInvalidSimulationStepNamesItsKeyAndLine) {
  const std::string text = kController + kBudget + "[simulation]\nstep = 0\n";
  const Located l = locate(error_of(text));
  EXPECT_EQ(l.line, line_of(text, "step = 0"));
  EXPECT_EQ(l.key, "simulation.step = 0");
}

TEST(JobFileErrorsSchema, AnInvalidOptimizerOptionNamesItsKeyAndLine) {
  const std::string text = kController + kBudget + "[optimizer]\nalgorithm = \"csa\"\npa = 7\n";
  const Located l = locate(error_of(text));
  EXPECT_EQ(l.line, line_of(text, "pa = 7"));
  EXPECT_EQ(l.key, "optimizer.pa = 7");
}

TEST(JobFileErrorsSchema, AnOptionOfAnotherAlgorithmIsRefused) {
  const std::string text = kController + kBudget + "[optimizer]\nalgorithm = \"LN_SBPLX\"\npa = 0.3\n";
  const Located l = locate(error_of(text));
  EXPECT_EQ(l.line, line_of(text, "pa = 0.3"));
  EXPECT_EQ(l.key, "optimizer.pa");
}

TEST(JobFileErrorsSchema, ABudgetWithoutALimitNamesItsTable) {
  const std::string text = kController + "[budget]\nstagnation_tolerance = 0.1\n";
  const Located l = locate(error_of(text));
  EXPECT_EQ(l.line, line_of(text, "[budget]"));
  EXPECT_EQ(l.key, "budget");
}

}  // namespace
}  // namespace quadtune
