// The study's robust part: the whole pipeline (TG, TG-R, held-out validations, K seeds) on a
// tiny budget in process, its resume across interruptions (bit-identical outputs), the
// existing tables unchanged by it, and the output side (fragility table, verdicts over seeds)
// on hand-made records.
#include "study/study.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "study/study_findings.hpp"
#include "study/study_index.hpp"
#include "study/study_report.hpp"
#include "study/study_robust.hpp"
#include "study/study_tables.hpp"
#include "test_support.hpp"
#include "tuner/jobs/run_directory.hpp"

namespace quadtune {
namespace {

namespace fs = std::filesystem;
using ::quadtune::testing::read_file;
using ::quadtune::testing::TempDir;

// Two controllers on p2p under the paper profile, 5 nests for 1 generation (15 evaluations),
// TG-R on 2 draws for 5 evaluations, 6 held-out runs, 2 optimizer seeds: the whole pipeline
// in seconds.
StudyOptions tiny(const fs::path& out) {
  StudyOptions o;
  o.out = out;
  o.data_dir = QUADTUNE_SOURCE_DIR "/data";
  o.generations = 1;
  o.nests = 5;
  o.threads = 2;
  o.robust_draws = 2;
  o.robust_evaluations = 5;
  o.validation_runs = 6;
  o.seeds = 2;
  o.profiles = {"paper"};
  o.controllers = {ControllerKind::PC, ControllerKind::WC};
  o.tasks = {TaskKind::P2P};
  return o;
}

// Every output file under DIR that a study writes from its results (not its working state),
// by relative path. The wall time is the one thing two runs may differ in: callers set it.
std::map<std::string, std::string> outputs(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), dir).string();
    if (rel.rfind("tuning/", 0) == 0) continue;  // checkpoints, logs, timings
    if (rel == "sessions.json") continue;        // the sessions' wall times
    out[rel] = read_file(e.path());
  }
  return out;
}

StudyResult finish(StudyResult r) {
  r.wall_s = r.total_wall_s = 1.0;
  r.sessions = 1;
  write_study_outputs(r);
  return r;
}

class StudyPipeline : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("study-robust");
    // CTest runs each test in a process of its own: the tiny study runs once per build of this
    // test (keyed by the executable) and each process resumes a copy of it, which reads every
    // tuning and validation back and runs only the cases.
    const fs::path shared = testing::shared_run(
        "study-robust-tiny", {{"/proc/self/exe", QUADTUNE_SOURCE_DIR "/data/gains"}, ""},
        [](const fs::path& d) { finish(run_study(tiny(d / "full"))); });
    shared_ = shared / "full";
    fs::copy(shared_, dir_->path() / "full", fs::copy_options::recursive);
    StudyOptions o = tiny(dir_->path() / "full");
    o.resume = true;
    full_ = new StudyResult(finish(run_study(o)));
  }
  static void TearDownTestSuite() {
    delete full_;
    delete dir_;
  }
  // The outputs of `other` equal those of the uninterrupted study byte for byte, but for the
  // study's own folder named in paths; files under `rerun` were rewritten by a rerun
  // validation, whose runs must be equal.
  static void expect_same_outputs(const fs::path& other, const std::string& rerun = "\x01") {
    const auto a = outputs(dir_->path() / "full");
    const auto b = outputs(other);
    ASSERT_EQ(a.size(), b.size());
    for (const auto& [rel, text] : a) {
      ASSERT_TRUE(b.count(rel)) << rel;
      if (rel.find(rerun) != std::string::npos) {
        if (rel.ends_with(".json")) {
          EXPECT_EQ(nlohmann::json::parse(text).at("run_list"), nlohmann::json::parse(b.at(rel)).at("run_list"));
        }
        continue;
      }
      const auto normal = [&](std::string t) {
        for (const std::string& from : {shared_.string(), (dir_->path() / "full").string(), other.string()})
          for (std::size_t p; (p = t.find(from)) != std::string::npos;) t.replace(p, from.size(), "<study>");
        return t;
      };
      const std::string x = normal(text), y = normal(b.at(rel));
      EXPECT_EQ(x, y) << rel;
    }
  }
  static TempDir* dir_;
  static StudyResult* full_;
  static inline fs::path shared_;  ///< where the copied study ran (its files name it)
};
TempDir* StudyPipeline::dir_ = nullptr;
StudyResult* StudyPipeline::full_ = nullptr;

TEST_F(StudyPipeline, TunesTgAndTgrWithEverySeedAndValidatesFourGainSetsOnOneDraw) {
  const StudyResult& r = *full_;
  ASSERT_FALSE(r.interrupted);
  EXPECT_EQ(r.tunings.size(), 2u);
  EXPECT_EQ(r.repeats.size(), 2u);
  EXPECT_EQ(r.robust.size(), 4u);          // 2 controllers x 2 seeds
  EXPECT_EQ(r.validations.size(), 12u);    // 2 x (untuned, TG x2, TG-R x2, PG)
  EXPECT_EQ(r.cases.size(), 12u);
  EXPECT_EQ(r.repeat_cases.size(), 4u);    // TG and TG-P of the second seed
  for (const auto& t : r.robust) EXPECT_EQ(t.evaluations, 5) << t.run_dir;
  for (ControllerKind c : {ControllerKind::PC, ControllerKind::WC}) {
    std::uint64_t seed = 0;
    for (const auto& v : r.validations) {
      if (v.controller != c) continue;
      EXPECT_EQ(v.runs, 6u);
      EXPECT_EQ(v.failures + v.completed, v.runs);
      if (seed == 0) seed = v.seed;
      EXPECT_EQ(v.seed, seed) << "one held-out draw for every gain set";
      EXPECT_TRUE(fs::exists(v.dir / "validation.html"));
    }
  }
  // The two seeds tune differently; the robust job draws the same set for both.
  EXPECT_NE(r.tunings[0].tuned.values, r.repeats[0].tuned.values);
  const std::string j1 = read_file(dir_->path() / "full" / "jobs" / "paper-pc-p2p-robust.toml");
  const std::string j2 = read_file(dir_->path() / "full" / "jobs" / "paper-pc-p2p-robust-s2.toml");
  EXPECT_NE(j1.find("plant = \"perturbed\""), std::string::npos);
  EXPECT_NE(j1.find("theorem1 = true"), std::string::npos);
  EXPECT_EQ(read_file(dir_->path() / "full" / "jobs" / "paper-wc-p2p-robust.toml").find("theorem1"),
            std::string::npos);
  const auto line = [](const std::string& text, const std::string& key) {
    const auto at = text.find("\n" + key + " = ", text.find("[uncertainty]"));
    return text.substr(at, text.find('\n', at + 1) - at);
  };
  EXPECT_EQ(line(j1, "seed"), line(j2, "seed"));
  EXPECT_EQ(line(j1, "samples"), "\nsamples = 2");
}

TEST_F(StudyPipeline, TunesEveryTgJobAgainByAutoAtCuckooSearchsEvaluationCount) {
  const StudyResult& r = *full_;
  ASSERT_EQ(r.auto_tunings.size(), 4u);  // 2 controllers x 2 seeds
  const fs::path d = dir_->path() / "full";
  // TG-A's job is TG's but for its name, optimizer and budget (and the comment saying so).
  const auto without = [](const std::string& text, const std::vector<std::string>& prefixes) {
    std::istringstream in(text);
    std::string line, out;
    while (std::getline(in, line)) {
      bool drop = false;
      for (const auto& p : prefixes) drop = drop || line.rfind(p, 0) == 0;
      if (!drop) out += line + "\n";
    }
    return out;
  };
  const std::vector<std::string> differing = {"# quadtune reproduce:", "name = ", "algorithm = ", "nests = ",
                                              "pa = ", "max_generations = ", "max_evaluations = "};
  for (const char* job : {"paper-pc-p2p", "paper-wc-p2p-s2"}) {
    std::string auto_job = job;
    auto_job.insert(std::string(job).find("-p2p") + 4, "-auto");
    const std::string tg = read_file(d / "jobs" / (std::string(job) + ".toml"));
    const std::string ta = read_file(d / "jobs" / (auto_job + ".toml"));
    EXPECT_EQ(without(ta, differing), without(tg, differing)) << auto_job;
    EXPECT_NE(ta.find("algorithm = \"auto\""), std::string::npos) << ta;
    EXPECT_NE(ta.find("max_evaluations = 15\n"), std::string::npos) << ta;  // 5 nests + 2 x 5 x 1 generation
  }
  for (const TuningRecord& t : r.auto_tunings) {
    EXPECT_EQ(t.gain_set, "TG-A");
    EXPECT_EQ(t.evaluations, 15) << t.run_dir;
    EXPECT_TRUE(fs::exists(d / "gains" / "auto" / (t.repeat > 1 ? "seed-2" : "") / "paper" /
                           (std::string(controller_kind_name(t.controller)) + "-p2p.json")));
  }
  // One row per TG tuning, its difference the two best costs' difference.
  std::istringstream csv(read_file(d / "tables" / "auto_vs_csa.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("profile,task,controller,seed,csa_L,auto_L,difference [W]", 0), 0u) << line;
  int rows = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    ASSERT_EQ(cells.size(), 9u) << line;
    EXPECT_NEAR(std::stod(cells[6]), std::stod(cells[5]) - std::stod(cells[4]), 1e-8) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 4);
  const std::string md = read_file(d / "findings.md");
  EXPECT_NE(md.find("## Cuckoo search against auto"), std::string::npos);
  EXPECT_NE(md.find("On the same 4 tuning jobs"), std::string::npos) << md.substr(md.find("## Cuckoo search against auto"));
}

TEST_F(StudyPipeline, WritesFragilityTablesGainsAndRobustFindings) {
  const fs::path d = dir_->path() / "full";
  for (const char* f : {"tables/fragility.md", "tables/fragility.csv", "tables/robust_tuning.md",
                        "tables/robust_tuning.csv", "gains/robust/paper/pc-p2p.json",
                        "gains/robust/seed-2/paper/wc-p2p.json", "gains/seed-2/paper/pc-p2p.json",
                        "gains/published/pc.json", "validation/paper-pc-p2p/tg-r-s2/validation.json"})
    EXPECT_TRUE(fs::exists(d / f)) << f;
  const std::string frag = read_file(d / "tables" / "fragility.csv");
  for (const char* set : {"untuned", "TG", "TG-R", "PG"}) EXPECT_NE(frag.find(set), std::string::npos);
  const std::string md = read_file(d / "findings.md");
  EXPECT_NE(md.find("## Robustness on a held-out draw"), std::string::npos);
  EXPECT_NE(md.find(" of 2"), std::string::npos) << "verdicts over 2 seeds";
  const std::string html = read_file(d / "report.html");
  EXPECT_NE(html.find("Robustness on a held-out draw"), std::string::npos);
  EXPECT_NE(html.find("Fragility on the held-out draw"), std::string::npos);
}

TEST_F(StudyPipeline, AValidationIsTheOneTunerValidationOfItsGainsAndJob) {
  // The study's record equals validate_gains on the robust job (no second implementation).
  const ValidationRecord* v = find_validation(*full_, "paper", ControllerKind::WC, TaskKind::P2P, "TG-R", 2);
  ASSERT_NE(v, nullptr);
  const auto j = nlohmann::json::parse(read_file(v->dir / "validation.json"));
  EXPECT_EQ(j.at("job").get<std::string>(), "paper-wc-p2p-robust");
  EXPECT_EQ(j.at("runs").get<std::size_t>(), 6u);
  EXPECT_NE(j.at("gains_file").get<std::string>().find("paper-wc-p2p-robust-s2"), std::string::npos);
}

TEST_F(StudyPipeline, AnInterruptedStudyResumesToBitIdenticalOutputs) {
  const fs::path out = dir_->path() / "resumed";
  StudyOptions o = tiny(out);
  long polls = 0, limit = 0;
  o.should_stop = [&] { return ++polls > limit; };
  int attempts = 0;
  StudyResult r;
  for (;;) {
    polls = 0;
    limit = 3;  // a few batches or validations per attempt
    r = run_study(o);
    ++attempts;
    if (!r.interrupted) break;
    o.resume = true;
    ASSERT_LT(attempts, 60) << "no progress";
  }
  EXPECT_GT(attempts, 3);
  finish(std::move(r));
  expect_same_outputs(out);
}

TEST_F(StudyPipeline, OneTuningAtATimeGivesTheOutputsOfTuningsSideBySide) {
  // tiny() has two threads, so the study above ran its tunings two at a time, each on one
  // thread (run_side_by_side); on one thread it runs them in turn, to the same bytes.
  const fs::path out = dir_->path() / "one-thread";
  StudyOptions o = tiny(out);
  o.threads = 1;
  std::vector<std::string> lines;
  o.on_status = [&](const std::string& s) { lines.push_back(s); };
  finish(run_study(o));
  expect_same_outputs(out);
  // In turn, in the study's order: TG of both seeds, TG-A, then TG-R (2 controllers x 2 seeds each).
  std::vector<std::string> tunings;
  for (const auto& l : lines)
    if (l.find("tuning") != std::string::npos) tunings.push_back(l);
  ASSERT_EQ(tunings.size(), 12u);
  EXPECT_EQ(tunings.front().find("[1/12] tuning PC"), 0u) << tunings.front();
  EXPECT_NE(tunings[4].find("] tuning by auto (TG-A) of PC"), std::string::npos) << tunings[4];
  EXPECT_EQ(tunings.back().find("[12/12] robust tuning (TG-R) of WC"), 0u) << tunings.back();
}

TEST_F(StudyPipeline, TuningsSideBySideStartLongestFirstToTheSameOutputs) {
  // Two threads: the tunings start in order of their simulations (evaluations x cases), so
  // that a long one does not run alone at the end. With 10 evaluations of 2 draws the TG-R
  // tunings (20 simulations) outweigh TG's and TG-A's (10) and start first; the outputs are
  // those of one tuning at a time in the study's order.
  std::map<std::string, std::string> by_threads[2];
  for (int threads : {2, 1}) {
    const fs::path out = dir_->path() / ("longest-first-" + std::to_string(threads));
    StudyOptions o = tiny(out);
    o.threads = threads;
    o.robust_evaluations = 10;
    std::vector<std::string> lines;
    o.on_status = [&](const std::string& s) { lines.push_back(s); };
    finish(run_study(o));
    std::vector<std::string> tunings;
    for (const auto& l : lines)
      if (l.find("tuning") != std::string::npos) tunings.push_back(l);
    ASSERT_EQ(tunings.size(), 12u);
    if (threads == 2) {
      for (std::size_t i = 0; i < 4; ++i)
        EXPECT_NE(tunings[i].find("robust tuning (TG-R)"), std::string::npos) << i << ": " << tunings[i];
      for (std::size_t i = 4; i < tunings.size(); ++i)
        EXPECT_EQ(tunings[i].find("robust tuning (TG-R)"), std::string::npos) << i << ": " << tunings[i];
    }
    for (auto [rel, text] : outputs(out)) {
      for (std::size_t p; (p = text.find(out.string())) != std::string::npos;) text.replace(p, out.string().size(), "<study>");
      by_threads[threads - 1][rel] = text;
    }
  }
  ASSERT_EQ(by_threads[0].size(), by_threads[1].size());
  for (const auto& [rel, text] : by_threads[1]) EXPECT_EQ(text, by_threads[0][rel]) << rel;
}

TEST_F(StudyPipeline, AStudyResumedOverSessionsReportsTheWallTimeOfThemAll) {
  const fs::path d = dir_->path() / "sessions";
  StudyOptions o = tiny(d);
  long polls = 0;
  o.should_stop = [&] { return ++polls > 3; };
  const StudyResult first = run_study(o);
  ASSERT_TRUE(first.interrupted);
  EXPECT_EQ(first.sessions, 1);
  EXPECT_EQ(first.total_wall_s, first.wall_s);
  o.should_stop = nullptr;
  o.resume = true;
  const StudyResult second = run_study(o);
  ASSERT_FALSE(second.interrupted);
  EXPECT_EQ(second.sessions, 2);
  EXPECT_DOUBLE_EQ(second.total_wall_s, first.wall_s + second.wall_s);
  const nlohmann::json j = nlohmann::json::parse(read_file(d / "sessions.json"));
  ASSERT_EQ(j.at("sessions").size(), 2u);
  EXPECT_TRUE(j["sessions"][0]["interrupted"].get<bool>());
  EXPECT_FALSE(j["sessions"][1]["interrupted"].get<bool>());
  write_study_outputs(second);
  EXPECT_NE(read_file(d / "findings.md").find(" over 2 sessions (the last "), std::string::npos);
}

TEST_F(StudyPipeline, AStudyKilledMidWriteRedoesOnlyWhatIsIncomplete) {
  // As if killed between a validation's two files, and after a tuning's last checkpoint but
  // before its best.json: the resume redoes exactly those, and the outputs do not change.
  const fs::path d = dir_->path() / "killed";
  fs::copy(dir_->path() / "full", d, fs::copy_options::recursive);
  fs::remove(d / "validation" / "paper-wc-p2p" / "tg-r" / "validation.html");
  fs::remove(d / "tuning" / "paper-pc-p2p-robust-s2" / "best.json");
  for (const char* f : {"tables", "findings.md", "report.html", "gains"}) fs::remove_all(d / f);
  StudyOptions o = tiny(d);
  o.resume = true;
  std::vector<std::string> lines;
  o.on_status = [&](const std::string& s) { lines.push_back(s); };
  finish(run_study(o));
  long tunings = 0, validations = 0;
  for (const auto& l : lines) {
    tunings += l.find("resuming") != std::string::npos;
    validations += l.find("validating") != std::string::npos;
  }
  EXPECT_EQ(tunings, 1);
  EXPECT_EQ(validations, 1);
  expect_same_outputs(d, "paper-wc-p2p/tg-r/validation");
}

TEST_F(StudyPipeline, ResumingAFinishedStudyReusesEveryTuningAndValidation) {
  const fs::path d = dir_->path() / "full";
  const auto stamp = fs::last_write_time(d / "validation" / "paper-pc-p2p" / "tg" / "validation.json");
  StudyOptions o = tiny(d);
  o.resume = true;
  std::vector<std::string> lines;
  o.on_status = [&](const std::string& s) { lines.push_back(s); };
  const StudyResult r = run_study(o);
  for (const auto& l : lines) EXPECT_EQ(l.find("validating"), std::string::npos) << l;
  for (const auto& l : lines) EXPECT_EQ(l.find("tuning"), std::string::npos) << l;
  EXPECT_EQ(fs::last_write_time(d / "validation" / "paper-pc-p2p" / "tg" / "validation.json"), stamp);
  ASSERT_EQ(r.validations.size(), full_->validations.size());
  for (std::size_t i = 0; i < r.validations.size(); ++i) {
    EXPECT_EQ(r.validations[i].median_L, full_->validations[i].median_L);
    EXPECT_EQ(r.validations[i].failure_upper_95, full_->validations[i].failure_upper_95);
  }
  // Another budget is another study: refused, nothing overwritten.
  o.validation_runs = 7;
  o.on_status = nullptr;
  EXPECT_THROW(run_study(o), TuneRefused);
}

TEST_F(StudyPipeline, WithoutTheRobustPartTheStudysTablesAreThoseItAlwaysWrote) {
  StudyOptions o = tiny(dir_->path() / "plain");
  o.robust = false;
  o.compare_auto = false;
  o.seeds = 1;
  const StudyResult r = finish(run_study(o));
  EXPECT_TRUE(r.robust.empty());
  EXPECT_TRUE(r.auto_tunings.empty());
  EXPECT_FALSE(fs::exists(dir_->path() / "plain" / "tables" / "auto_vs_csa.csv"));
  EXPECT_FALSE(fs::exists(dir_->path() / "plain" / "jobs" / "paper-pc-p2p-auto.toml"));
  EXPECT_TRUE(r.validations.empty());
  EXPECT_FALSE(fs::exists(dir_->path() / "plain" / "tables" / "fragility.csv"));
  EXPECT_FALSE(fs::exists(dir_->path() / "plain" / "validation"));
  // TG with the first seed is the same tuning with or without the robust part and repeats.
  for (const char* stem : {"cost_index", "cost_L", "errors_p2p", "reduction", "tuning", "details"})
    for (const char* ext : {".md", ".csv"})
      EXPECT_EQ(read_file(dir_->path() / "plain" / "tables" / (std::string(stem) + ext)),
                read_file(dir_->path() / "full" / "tables" / (std::string(stem) + ext)))
          << stem << ext;
  const std::string md = read_file(dir_->path() / "plain" / "findings.md");
  EXPECT_EQ(md.find("Robustness"), std::string::npos);
  EXPECT_EQ(md.find(" of 1"), std::string::npos);
}

// ---- output side on hand-made records ----

ValidationRecord record(ControllerKind c, const std::string& set, int repeat, std::size_t failures,
                        double median) {
  ValidationRecord v;
  v.profile = "paper";
  v.controller = c;
  v.task = TaskKind::P2P;
  v.gain_set = set;
  v.repeat = repeat;
  v.runs = 1000;
  v.failures = failures;
  v.completed = 1000 - failures;
  v.failure_upper_95 = failures == 0 ? 0.0029914 : 0.01;
  v.median_L = median;
  v.worst_L = median + 3.0;
  v.infeasible_fraction = 0.001;
  return v;
}

StudyResult hand_made(int seeds) {
  StudyResult r;
  r.options.seeds = seeds;
  for (ControllerKind c : {ControllerKind::PC, ControllerKind::SC}) {
    r.validations.push_back(record(c, "untuned", 1, 0, 45.0));
    r.validations.push_back(record(c, "PG", 1, 0, 44.0));
    for (int k = 1; k <= seeds; ++k) {
      // Seed 2 of SC: TG-R fails 3 runs, more than its TG (1), and its median is above untuned.
      const bool bad = c == ControllerKind::SC && k == 2;
      r.validations.push_back(record(c, "TG", k, 1, 42.0));
      r.validations.push_back(record(c, "TG-R", k, bad ? 3 : 0, bad ? 46.0 : 41.0));
    }
  }
  return r;
}

TEST(StudyRobustOutputs, VerdictsCountTheSeedsTheyHoldIn) {
  const StudyResult r = hand_made(3);
  const auto v = evaluate_robust_findings(r);
  ASSERT_EQ(v.size(), 3u);
  for (const auto& x : v) {
    EXPECT_EQ(x.holds, std::optional<bool>(true));
    ASSERT_EQ(x.per_seed.size(), 3u);
    EXPECT_EQ(verdict_text(x.holds, x.per_seed), "holds in 2 of 3");
  }
  const auto t = robust_verdict_table(v);
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(t.rows[0][1], "holds in 2 of 3");
  EXPECT_NE(robust_findings_markdown(v, r).find("seed 2 does not hold"), std::string::npos);
}

TEST(StudyRobustOutputs, OneSeedGivesPlainVerdictsAndAMissingRecordIsNotEvaluated) {
  StudyResult r = hand_made(1);
  auto v = evaluate_robust_findings(r);
  for (const auto& x : v) {
    EXPECT_TRUE(x.per_seed.empty());
    EXPECT_EQ(verdict_text(x.holds, x.per_seed), "holds");
  }
  std::erase_if(r.validations, [](const ValidationRecord& x) {
    return x.controller == ControllerKind::SC && x.gain_set == "TG";
  });
  v = evaluate_robust_findings(r);
  EXPECT_EQ(v[0].holds, std::optional<bool>(true));   // (e) needs TG-R only
  EXPECT_EQ(v[2].holds, std::nullopt);                // (g) needs TG
  EXPECT_EQ(verdict_text(std::nullopt, {true, std::nullopt, false}), "holds in 1 of 3, 1 not evaluated");
}

TEST(StudyRobustOutputs, TheFragilityTableListsTheFourGainSetsSideBySide) {
  const StudyTable t = fragility_table(hand_made(2));
  ASSERT_EQ(t.rows.size(), 2u * 6u);  // per controller: untuned, TG x2, TG-R x2, PG
  EXPECT_EQ(t.rows[0][3].text, "untuned");
  EXPECT_EQ(t.rows[0][4].text, "-");
  EXPECT_EQ(t.rows[1][3].text, "TG");
  EXPECT_EQ(*t.rows[2][4].number, 2.0);
  EXPECT_EQ(t.rows[3][3].text, "TG-R");
  EXPECT_EQ(t.rows[5][3].text, "PG");
  EXPECT_NEAR(*t.rows[3][7].number, 0.29914, 1e-9);  // upper bound in percent
  EXPECT_EQ(robust_tables(StudyResult{}).size(), 0u);
}

}  // namespace
}  // namespace quadtune
