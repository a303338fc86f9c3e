// Gain sets as data: the shipped files, JSON round trips, and the error messages.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <unistd.h>

#include "core/gain_set.hpp"

namespace quadtune {
namespace {

namespace fs = std::filesystem;

std::string data_file(const std::string& set, ControllerKind k) {
  return std::string(QUADTUNE_SOURCE_DIR) + "/data/gains/" + set + "/" +
         std::string(controller_kind_name(k)) + ".json";
}

class GainSetFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("quadtune_gain_set_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Writes `text` to a file in the test folder and returns its path.
  std::string file(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }

  /// The message of the GainSetError read_gain_set throws for `text`.
  std::string error_for(const std::string& text) {
    const std::string p = file("g.json", text);
    try {
      (void)read_gain_set(p);
    } catch (const GainSetError& e) {
      return e.what();
    }
    return "no error";
  }

  fs::path dir_;
};

/// A complete, valid PC gains object, with `key` replaced by `value` (raw JSON text), or
/// removed when value is empty.
std::string pc_text(const std::string& key = "", const std::string& value = "",
                    const std::string& extra_gain = "") {
  std::string gains;
  const GainSet g = paper_gains(ControllerKind::PC);
  for (std::size_t i = 0; i < g.names.size(); ++i) {
    std::string v = nlohmann::json(g.values[static_cast<Eigen::Index>(i)]).dump();
    if (g.names[i] == key) {
      if (value.empty()) continue;
      v = value;
    }
    gains += (gains.empty() ? "" : ", ") + ("\"" + g.names[i] + "\": " + v);
  }
  if (!extra_gain.empty()) gains += ", " + extra_gain;
  return "{\"schema\": \"quadtune-gains/1\", \"controller\": \"pc\", \"gains\": {" + gains + "}}";
}

TEST(GainSet, PaperDataFilesEqualPaperGains) {
  for (ControllerKind k : kAllControllerKinds) {
    const GainSet file = read_gain_set(data_file("paper", k));
    const GainSet code = paper_gains(k);
    SCOPED_TRACE(std::string(controller_kind_name(k)));
    EXPECT_EQ(file.controller, k);
    EXPECT_EQ(file.names, code.names);
    EXPECT_EQ(file.values, code.values);
    EXPECT_EQ(file.name, code.name);
    EXPECT_EQ(file.source, code.source);
  }
}

TEST(GainSet, UntunedDataFilesLoadAndDifferFromPaper) {
  for (ControllerKind k : kAllControllerKinds) {
    const GainSet g = read_gain_set(data_file("untuned", k));
    SCOPED_TRACE(std::string(controller_kind_name(k)));
    EXPECT_EQ(g.controller, k);
    EXPECT_EQ(g.name, "untuned");
    EXPECT_EQ(g.names, gain_names(k));
    EXPECT_NE(g.values, paper_gains(k).values);
  }
}

TEST_F(GainSetFiles, WriteThenReadGivesTheSameSet) {
  for (ControllerKind k : kAllControllerKinds) {
    GainSet g = paper_gains(k);
    g.values[0] = 0.1 + 1e-13;  // not a short decimal: must survive exactly
    g.name = "round trip";
    const fs::path p = dir_ / "sub" / "g.json";
    write_gain_set(p, g);
    const GainSet r = read_gain_set(p);
    EXPECT_EQ(r.controller, g.controller);
    EXPECT_EQ(r.names, g.names);
    EXPECT_EQ(r.values, g.values);
    EXPECT_EQ(r.name, g.name);
    EXPECT_EQ(r.source, g.source);
  }
}

TEST(GainSet, JsonRoundTripIgnoresExtraFields) {
  const GainSet g = paper_gains(ControllerKind::SC);
  nlohmann::json j = to_json(g);
  EXPECT_EQ(j["schema"], "quadtune-gains/1");
  EXPECT_EQ(j["controller"], "sc");
  EXPECT_EQ(j["gains"]["lbar_theta"], 78.4185);
  j["job"] = "tune-sc";
  j["cost"] = {{"L", 41.2}};
  const GainSet r = parse_gain_set(j, "best.json");
  EXPECT_EQ(r.values, g.values);
  EXPECT_EQ(r.names, g.names);
}

TEST(GainSet, OrderedValuesLookNamesUp) {
  GainSet g = paper_gains(ControllerKind::WC);
  const Eigen::VectorXd canon = g.values;
  std::swap(g.names[0], g.names[5]);
  std::swap(g.values[0], g.values[5]);
  EXPECT_EQ(ordered_gain_values(g), canon);
  g.names[0] = g.names[1];
  EXPECT_THROW(ordered_gain_values(g), std::invalid_argument);
}

TEST_F(GainSetFiles, MissingFileIsNamed) {
  const std::string p = (dir_ / "nope.json").string();
  try {
    (void)read_gain_set(p);
    FAIL();
  } catch (const GainSetError& e) {
    EXPECT_EQ(std::string(e.what()), p + ": no such file");
  }
}

TEST_F(GainSetFiles, SyntaxErrorGivesLineAndColumn) {
  const std::string msg = error_for("{\n  \"controller\": \"pc\",\n  \"gains\": {,}\n}\n");
  const std::string p = (dir_ / "g.json").string();
  EXPECT_EQ(msg.rfind(p + ": invalid JSON: parse error at line 3, column 13: ", 0), 0u) << msg;
}

TEST_F(GainSetFiles, MissingControllerIsNamed) {
  EXPECT_EQ(error_for("{\"gains\": {}}"),
            (dir_ / "g.json").string() +
                ": controller missing: expected one of \"pc\", \"wc\", \"mc\", \"sc\", \"px4\"");
}

TEST_F(GainSetFiles, UnknownControllerIsNamed) {
  EXPECT_EQ(error_for("{\"controller\": \"xc\", \"gains\": {}}"),
            (dir_ / "g.json").string() +
                ": controller = \"xc\": expected one of \"pc\", \"wc\", \"mc\", \"sc\", \"px4\"");
}

TEST_F(GainSetFiles, MissingGainIsNamed) {
  EXPECT_EQ(error_for(pc_text("kp_x")),
            (dir_ / "g.json").string() + ": gains.kp_x missing: expected a number");
}

TEST_F(GainSetFiles, UnknownGainIsNamed) {
  const std::string msg = error_for(pc_text("", "", "\"kp_q\": 1"));
  EXPECT_EQ(msg.rfind((dir_ / "g.json").string() +
                          ": gains.kp_q: unknown gain for controller pc (expected kp_x, kp_y, ",
                      0),
            0u)
      << msg;
}

TEST_F(GainSetFiles, NonNumberGainIsNamed) {
  EXPECT_EQ(error_for(pc_text("ki_z", "\"abc\"")),
            (dir_ / "g.json").string() + ": gains.ki_z = \"abc\": expected a number");
}

TEST_F(GainSetFiles, NegativeGainIsNamed) {
  EXPECT_EQ(error_for(pc_text("kd_y", "-1")),
            (dir_ / "g.json").string() + ": gains.kd_y = -1: must be a finite number >= 0");
}

TEST_F(GainSetFiles, WrongSchemaIsNamed) {
  EXPECT_EQ(error_for("{\"schema\": \"quadtune-gains/2\", \"controller\": \"pc\"}"),
            (dir_ / "g.json").string() +
                ": schema = \"quadtune-gains/2\": expected \"quadtune-gains/1\"");
}

TEST_F(GainSetFiles, MissingGainsObjectIsNamed) {
  EXPECT_EQ(error_for("{\"controller\": \"mc\"}"),
            (dir_ / "g.json").string() + ": gains missing: expected an object of gain values");
}

TEST(GainSet, NonFiniteGainIsNamed) {
  nlohmann::json j = to_json(paper_gains(ControllerKind::PC));
  j["gains"]["lambda_psi"] = std::numeric_limits<double>::infinity();
  try {
    (void)parse_gain_set(j, "job.json");
    FAIL();
  } catch (const GainSetError& e) {
    EXPECT_STREQ(e.what(), "job.json: gains.lambda_psi = inf: must be a finite number >= 0");
  }
}

TEST(GainSet, TopLevelMustBeAnObject) {
  try {
    (void)parse_gain_set(nlohmann::json::array(), "a.json");
    FAIL();
  } catch (const GainSetError& e) {
    EXPECT_STREQ(e.what(), "a.json: expected a JSON object at the top level, got array");
  }
}

}  // namespace
}  // namespace quadtune
