// `quadtune export --format px4-params | px4-shell` of a tuned px4 run
// (docs/px4.md#loading-the-result-in-qgroundcontrol): the file QGroundControl loads holds the
// tuned values, its rollback the values the run started from, and what cannot be a PX4 file is
// refused with exit 2.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sstream>

#include "core/px4/params_file.hpp"
#include "test_support.hpp"

namespace quadtune::testing {
namespace {

// A px4 job small enough to tune in a second: four parameters, 40 evaluations.
constexpr const char* kJob = R"(name = "px4-export"
seed = 3
[controller]
kind = "px4"
free = ["MC_ROLLRATE_P", "MC_PITCHRATE_P", "MPC_XY_P", "MPC_XY_VEL_P_ACC"]
[airframe]
preset = "x500"
[[scenarios]]
task = "px4-step"
[uncertainty]
samples = 3
seed = 5
mass = { dist = "uniform", rel = 0.2 }
wind_x = { dist = "uniform", range = [-1.0, 1.0] }
[optimizer]
algorithm = "cmaes"
[budget]
max_evaluations = 40
[validation]
runs = 20
)";

/// The best.json of kJob's run, tuned once per build and shared by the tests.
std::string tuned_best_json() {
  const auto dir = shared_run("px4-export-tune", {{}, kJob}, [](const std::filesystem::path& d) {
    write_file(d / "job.toml", kJob);
    const CommandResult r = run_quadtune("tune '" + (d / "job.toml").string() + "' --out '" + (d / "run").string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  });
  return (dir / "run" / "best.json").string();
}

nlohmann::json read_json(const std::string& path) { return nlohmann::json::parse(read_file(path)); }

TEST(Px4Export, ParamsFileHoldsTheTunedValuesAndItsRollbackTheBaseValues) {
  const std::string best = tuned_best_json();
  const nlohmann::json j = read_json(best);
  TempDir dir("px4-export");
  const std::string out = (dir / "tuned.params").string();
  const CommandResult r = run_quadtune("export '" + best + "' --format px4-params --out '" + out + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find("wrote " + out + "\n"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("wrote " + (dir / "tuned.rollback.params").string() + " (the base values: load it to undo)"),
            std::string::npos)
      << r.err;

  const px4::ParamsFile tuned = px4::read_params_file(out);
  const px4::ParamsFile rollback = px4::read_params_file(dir / "tuned.rollback.params");
  ASSERT_EQ(tuned.params_set, static_cast<int>(j["free"].size()));
  ASSERT_EQ(rollback.params_set, static_cast<int>(j["free"].size()));
  EXPECT_TRUE(tuned.warnings.empty());
  EXPECT_EQ(tuned.sysid, 1);
  EXPECT_EQ(tuned.compid, 1);
  for (const auto& name : j["free"]) {
    const std::string n = name.get<std::string>();
    // PX4 stores float32: the file gives back the float each best.json value is.
    EXPECT_EQ(tuned.params.real(n), static_cast<float>(j["gains"][n].get<double>())) << n;
    EXPECT_EQ(rollback.params.real(n), static_cast<float>(j["base_values"][n].get<double>())) << n;
  }
  const std::string text = read_file(out);
  EXPECT_NE(text.find("# job: px4-export\n"), std::string::npos) << text;
  EXPECT_NE(text.find("# validation "), std::string::npos) << text;
}

TEST(Px4Export, ShellLinesSetTheTunedValuesAndTheRollbackSetsTheBaseValues) {
  const std::string best = tuned_best_json();
  const nlohmann::json j = read_json(best);
  TempDir dir("px4-shell");
  const std::string out = (dir / "tuned.txt").string();
  const CommandResult r = run_quadtune("export '" + best + "' --format px4-shell --out '" + out + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("wrote " + (dir / "tuned.rollback.txt").string() + " (the base values: paste it into the shell"),
            std::string::npos)
      << r.err;
  for (const auto& [file, values] : {std::pair{out, j["gains"]}, std::pair{(dir / "tuned.rollback.txt").string(), j["base_values"]}}) {
    std::istringstream in(read_file(file));
    std::size_t sets = 0;
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("#", 0) == 0) continue;
      std::istringstream words(line);
      std::string param, set, name, value;
      words >> param >> set >> name >> value;
      ASSERT_EQ(param + " " + set, "param set") << line;
      EXPECT_EQ(static_cast<float>(std::stod(value)), static_cast<float>(values[name].get<double>())) << file << ": " << line;
      ++sets;
    }
    EXPECT_EQ(sets, j["free"].size()) << file;
  }
}

TEST(Px4Export, IdsOutsideAByteExitTwoAndWriteNothing) {
  const std::string best = tuned_best_json();
  TempDir dir("px4-ids");
  const std::string out = (dir / "t.params").string();
  const CommandResult r = run_quadtune("export '" + best + "' --format px4-params --sysid 256 --out '" + out + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--sysid = 256: expected a MAVLink system id 0..255"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_FALSE(std::filesystem::exists(dir / "t.rollback.params"));
  const CommandResult ok = run_quadtune("export '" + best + "' --format px4-params --sysid 3 --compid 0");
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_EQ(px4::read_params_text(ok.out, "stdout").sysid, 3);
  EXPECT_EQ(run_quadtune("export '" + best + "' --format json --sysid 3").exit_code, 2);
}

TEST(Px4Export, APaperControllersGainsAreRefused) {
  const std::string pc = source_path("data/gains/paper/pc.json");
  for (const char* format : {"px4-params", "px4-shell"}) {
    const CommandResult r = run_quadtune("export '" + pc + "' --format " + format);
    EXPECT_EQ(r.exit_code, 2) << format;
    EXPECT_NE(r.err.find(std::string(format) + " exports the px4 controller's parameters; " + pc + " holds pc gains"),
              std::string::npos)
        << r.err;
    EXPECT_TRUE(r.out.empty());
  }
}

TEST(Px4Export, TheOtherFormatsOfAPx4RunStillExport) {
  const std::string best = tuned_best_json();
  for (const char* format : {"json", "csv", "yaml", "cpp", "ros2", "matlab"}) {
    const CommandResult r = run_quadtune("export '" + best + "' --format " + format);
    EXPECT_EQ(r.exit_code, 0) << format << ": " << r.err;
    EXPECT_NE(r.out.find("MC_ROLLRATE_P"), std::string::npos) << format;
  }
}

}  // namespace
}  // namespace quadtune::testing
