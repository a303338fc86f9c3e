// The study's job files (study/study_jobs.hpp), now JobSpecs written by the job writer, read
// as the same jobs as the texts the study wrote before (kept below as the reference, with the
// names and seeds of study/study.cpp): every TG, TG-A and TG-R job of a quick study with two
// optimizer seeds, and of a full one.
#include "study/study_jobs.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>

#include "job_description.hpp"
#include "tuner/jobs/job.hpp"

namespace quadtune {
namespace {

namespace fs = std::filesystem;

// ---- the texts the study wrote before (by string concatenation and find/replace) ----

std::string job_name(const std::string& profile, ControllerKind c, TaskKind t) {
  return profile + "-" + std::string(controller_kind_name(c)) + "-" + std::string(task_kind_name(t));
}
std::string repeat_suffix(int repeat) { return repeat > 1 ? "-s" + std::to_string(repeat) : ""; }
std::uint64_t tg_seed(const StudyOptions& o, int index, int repeat) {
  return o.seed * 1000 + static_cast<std::uint64_t>(index) + 100000ULL * static_cast<std::uint64_t>(repeat - 1);
}
std::uint64_t tgr_seed(const StudyOptions& o, int index, int repeat) { return tg_seed(o, index, repeat) + 500; }
std::uint64_t draws_seed(const StudyOptions& o, int index) {
  return o.seed * 1000 + 200 + 2 * static_cast<std::uint64_t>(index);
}

std::string old_job_text(const StudyOptions& o, const std::string& profile, ControllerKind c, TaskKind t,
                         std::uint64_t seed, int repeat = 1) {
  std::ostringstream os;
  os << "# quadtune reproduce: tuning of " << controller_kind_label(c) << " on " << task_kind_name(t)
     << "-T, " << profile << " profile" << (o.quick ? " (quick budget)" : "");
  if (repeat > 1) os << ", optimizer seed " << repeat << " of " << o.seeds;
  os << ".\n"
     << "# Rerun alone with: quadtune tune <this file> --out DIR\n"
     << "name = \"" << job_name(profile, c, t) << repeat_suffix(repeat) << "\"\n"
     << "seed = " << seed << "\n\n"
     << "[controller]\nkind = \"" << controller_kind_name(c) << "\"\n"
     << "base_gains = \"../gains/untuned/" << controller_kind_name(c) << ".json\"\n\n"
     << "[task]\nkind = \"" << task_kind_name(t) << "\"\ntraj = \"T\"\nprofile = \"" << profile << "\"\n\n"
     << "[[scenarios]]\nplant = \"nominal\"\n\n"
     << "[optimizer]\nalgorithm = \"csa\"\nnests = " << o.nests << "\npa = " << o.pa << "\n\n"
     << "[budget]\nmax_generations = " << o.effective_generations() << "\n\n"
     << "# The study scores every gain set on its own cases; no per-tuning validation.\n"
     << "[validation]\nruns = 0\n";
  return os.str();
}

long tg_evaluations(const StudyOptions& o) { return o.nests + 2L * o.nests * o.effective_generations(); }

std::string old_auto_job_text(const StudyOptions& o, const std::string& profile, ControllerKind c, TaskKind t,
                              std::uint64_t seed, int repeat) {
  std::string text = old_job_text(o, profile, c, t, seed, repeat);
  auto swap = [&](const std::string& from, const std::string& to) {
    const std::size_t at = text.find(from);
    if (at == std::string::npos) throw std::logic_error("auto_job_text: no " + from);
    text.replace(at, from.size(), to);
  };
  auto table = [&](const std::string& header) {
    const std::size_t at = text.find(header);
    if (at == std::string::npos) throw std::logic_error("auto_job_text: no " + header);
    return text.substr(at, text.find("\n\n", at) - at);
  };
  swap("# quadtune reproduce: tuning of", "# quadtune reproduce: tuning by auto (TG-A, the comparison) of");
  swap("name = \"" + job_name(profile, c, t) + repeat_suffix(repeat) + "\"",
       "name = \"" + job_name(profile, c, t) + "-auto" + repeat_suffix(repeat) + "\"");
  swap(table("[optimizer]\n"), "[optimizer]\nalgorithm = \"auto\"");
  swap(table("[budget]\n"), "[budget]\nmax_evaluations = " + std::to_string(tg_evaluations(o)));
  return text;
}

std::string old_robust_job_text(const StudyOptions& o, const std::string& profile, ControllerKind c, TaskKind t,
                                int index, int repeat) {
  const std::uint64_t u = draws_seed(o, index);
  std::ostringstream os;
  os << "# quadtune reproduce: robust tuning (TG-R) of " << controller_kind_label(c) << " on "
     << task_kind_name(t) << "-T, " << profile << " profile" << (o.quick ? " (quick budget)" : "");
  if (repeat > 1) os << ", optimizer seed " << repeat << " of " << o.seeds;
  os << ".\n"
     << "# The paper's perturbed plant crossed with " << o.robust_draws
     << " draws of the true vehicle and a wind (docs/reproduce.md#robustness).\n"
     << "# Rerun alone with: quadtune tune <this file> --out DIR\n"
     << "name = \"" << job_name(profile, c, t) << "-robust" << repeat_suffix(repeat) << "\"\n"
     << "seed = " << tgr_seed(o, index, repeat) << "\n\n"
     << "[controller]\nkind = \"" << controller_kind_name(c) << "\"\n"
     << "base_gains = \"../gains/untuned/" << controller_kind_name(c) << ".json\"\n\n"
     << "[task]\nkind = \"" << task_kind_name(t) << "\"\ntraj = \"T\"\nprofile = \"" << profile << "\"\n\n"
     << "[[scenarios]]\nlabel = \"perturbed\"\nplant = \"perturbed\"\nseed = " << o.seed << "\n\n"
     << "[uncertainty]\nsamples = " << o.robust_draws << "\nseed = " << u << "\n"
     << "m = { dist = \"uniform\", rel = 0.25 }\n"
     << "Ixx = { dist = \"uniform\", rel = 0.25 }\n"
     << "Iyy = { dist = \"uniform\", rel = 0.25 }\n"
     << "Izz = { dist = \"uniform\", rel = 0.25 }\n"
     << "b = { dist = \"normal\", rel_sd = 0.05 }\n"
     << "k1e = { dist = \"uniform\", rel = 0.5 }\n"
     << "wind_x = { dist = \"uniform\", range = [-1.5, 1.5] }\n"
     << "wind_y = { dist = \"uniform\", range = [-1.5, 1.5] }\n\n"
     << "[objective]\naggregate = \"cvar\"\ncvar_level = 0.75\n\n";
  if (c == ControllerKind::PC) os << "[constraints]\ntheorem1 = true\ntheorem1_mass_range = false\n\n";
  os << "[optimizer]\nalgorithm = \"csa\"\nnests = " << o.nests << "\npa = " << o.pa << "\n\n"
     << "[budget]\nmax_evaluations = " << o.effective_robust_evaluations() << "\n\n"
     << "# The study validates every gain set on the same held-out draw (this seed); none here.\n"
     << "[validation]\nruns = 0\nseed = " << (u + 1) << "\n";
  return os.str();
}

// ---- the comparison ----

/// A study job file as the study reads it: from DIR/jobs, its gains in DIR/gains/untuned
/// (here the committed data/, which has the same layout).
JobSpec read_job(const std::string& text, const std::string& name) {
  const fs::path jobs = QUADTUNE_SOURCE_DIR "/data/jobs";
  return parse_job_text(text, (jobs / (name + ".toml")).string(), jobs);
}

void expect_every_job_unchanged(const StudyOptions& o) {
  int index = 0, compared = 0;
  for (const char* profile : {"paper", "default"})
    for (ControllerKind c : kAllControllerKinds)
      for (TaskKind t : {TaskKind::P2P, TaskKind::Helix}) {
        ++index;
        const GainSet untuned = read_gain_set(fs::path(QUADTUNE_SOURCE_DIR "/data/gains/untuned") /
                                              (std::string(controller_kind_name(c)) + ".json"));
        for (int repeat = 1; repeat <= o.seeds; ++repeat) {
          const std::string base = job_name(profile, c, t);
          SCOPED_TRACE(base + repeat_suffix(repeat));
          const std::uint64_t seed = tg_seed(o, index, repeat);
          const std::string tg = base + repeat_suffix(repeat);
          const std::string tga = base + "-auto" + repeat_suffix(repeat);
          const std::string tgr = base + "-robust" + repeat_suffix(repeat);
          const std::string tg_text = study_tg_job_text(o, {profile, c, t, tg, seed, repeat, untuned});
          const std::string tga_text =
              study_auto_job_text(o, {profile, c, t, tga, seed, repeat, untuned}, tg_evaluations(o));
          const std::string tgr_text = study_robust_job_text(
              o, {profile, c, t, tgr, tgr_seed(o, index, repeat), repeat, untuned}, draws_seed(o, index));
          EXPECT_EQ(testing::describe_job(read_job(tg_text, tg)),
                    testing::describe_job(read_job(old_job_text(o, profile, c, t, seed, repeat), tg)))
              << tg_text;
          EXPECT_EQ(testing::describe_job(read_job(tga_text, tga)),
                    testing::describe_job(read_job(old_auto_job_text(o, profile, c, t, seed, repeat), tga)))
              << tga_text;
          EXPECT_EQ(testing::describe_job(read_job(tgr_text, tgr)),
                    testing::describe_job(read_job(old_robust_job_text(o, profile, c, t, index, repeat), tgr)))
              << tgr_text;
          compared += 3;
        }
      }
  EXPECT_EQ(compared, 3 * 16 * o.seeds);
}

TEST(StudyJobs, EveryJobOfAQuickStudyReadsAsTheTextsTheStudyWroteBefore) {
  StudyOptions o;
  o.quick = true;
  o.seeds = 2;
  expect_every_job_unchanged(o);
}

TEST(StudyJobs, EveryJobOfAFullStudyReadsAsBefore) {
  StudyOptions o;
  o.seed = 3;
  o.nests = 9;
  o.robust_draws = 5;
  expect_every_job_unchanged(o);
}

TEST(StudyJobs, AJobFileSaysWhatItIsAndHowToRerunIt) {
  StudyOptions o;
  o.quick = true;
  o.seeds = 2;
  const GainSet untuned = read_gain_set(QUADTUNE_SOURCE_DIR "/data/gains/untuned/pc.json");
  EXPECT_EQ(study_robust_job_text(o, {"paper", ControllerKind::PC, TaskKind::P2P, "paper-pc-p2p-robust-s2", 100501, 2, untuned}, 202),
            "# quadtune reproduce: robust tuning (TG-R) of PC on p2p-T, paper profile (quick budget), optimizer seed 2 of 2.\n"
            "# The paper's perturbed plant crossed with 8 draws of the true vehicle and a wind (docs/reproduce.md#robustness).\n"
            "# Rerun alone with: quadtune tune <this file> --out DIR\n"
            "# Theorem 1 at the drawn masses only, as when the committed study was made (docs/reproduce.md).\n"
            "# The study validates every gain set on the same held-out draw ([validation] seed); none here.\n"
            "name = \"paper-pc-p2p-robust-s2\"\n"
            "seed = 100501\n"
            "\n"
            "[controller]\n"
            "kind = \"pc\"\n"
            "base_gains = \"../gains/untuned/pc.json\"\n"
            "\n"
            "[task]\n"
            "profile = \"paper\"\n"
            "\n"
            "[[scenarios]]\n"
            "plant = \"perturbed\"\n"
            "\n"
            "[uncertainty]\n"
            "samples = 8\n"
            "seed = 202\n"
            "m = { dist = \"uniform\", rel = 0.25 }\n"
            "Ixx = { dist = \"uniform\", rel = 0.25 }\n"
            "Iyy = { dist = \"uniform\", rel = 0.25 }\n"
            "Izz = { dist = \"uniform\", rel = 0.25 }\n"
            "b = { dist = \"normal\", rel_sd = 0.05 }\n"
            "k1e = { dist = \"uniform\", rel = 0.5 }\n"
            "wind_x = { dist = \"uniform\", range = [-1.5, 1.5] }\n"
            "wind_y = { dist = \"uniform\", range = [-1.5, 1.5] }\n"
            "\n"
            "[objective]\n"
            "aggregate = \"cvar\"\n"
            "cvar_level = 0.75\n"
            "\n"
            "[constraints]\n"
            "theorem1 = true\n"
            "theorem1_mass_range = false\n"
            "\n"
            "[validation]\n"
            "runs = 0\n"
            "seed = 203\n"
            "\n"
            "[optimizer]\n"
            "algorithm = \"csa\"\n"
            "\n"
            "[budget]\n"
            "max_evaluations = 15\n");
}

}  // namespace
}  // namespace quadtune
