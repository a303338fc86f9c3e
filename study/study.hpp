#pragma once
// The paper's study reproduced (Miranda-Colorado & Aguilar 2019, section 5): for every
// profile (paper, default), controller (PC, WC, MC, SC) and task (p2p, helix), tune with
// cuckoo search (15 nests, pa = 0.5) on the T references from the untuned gains, minimising L;
// then evaluate the cases NTNG, TG, NTNG-P, TG-P, and the paper's published gains in TG and
// TG-P (named PG and PG-P here).
//
// Each tuning is an ordinary tuning job (written to DIR/jobs/ so that it can be rerun alone)
// with its own checkpoint under DIR/tuning/, so the study resumes exactly like `tune`.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/controllers/controller_kind.hpp"
#include "core/gain_set.hpp"
#include "core/scenario.hpp"
#include "core/simulation.hpp"
#include "tuner/tune_run.hpp"

namespace quadtune {

struct StudyOptions {
  bool quick = false;                  ///< small budgets: minutes instead of a night
  long generations = 200;              ///< per tuning (full study); quick uses 6
  int nests = 15;                      ///< the paper's
  double pa = 0.5;                     ///< the paper's
  std::uint64_t seed = 1;              ///< optimizer seeds derive from it; also the noise seed
  int threads = 0;                     ///< 0 = all cores
  bool resume = false;
  std::filesystem::path out = "reproduce";
  std::filesystem::path data_dir;      ///< holds gains/untuned/*.json
  std::function<bool()> should_stop;
  std::function<void(const std::string&)> on_status;  ///< one line per step, for people
  std::function<void(const TuneProgress&)> on_progress;  ///< inside each tuning run

  [[nodiscard]] std::optional<std::string> validate() const;
  long effective_generations() const { return quick ? 6 : generations; }
};

/// A time series thinned for plots (every `stride`-th grid sample).
struct ThinSeries {
  std::vector<double> t, L;
  std::vector<Vec3> e_pos, e_att;
  std::vector<Vec4> currents;
};

struct HistoryPoint {
  long evaluations = 0;
  double best = 0.0;
};

struct TuningRecord {
  std::string profile;               ///< "paper" | "default"
  ControllerKind controller = ControllerKind::PC;
  TaskKind task = TaskKind::P2P;
  GainSet untuned, tuned;
  double base_cost = 0.0, best_cost = 0.0;
  long evaluations = 0;
  std::string stop_reason;
  std::vector<HistoryPoint> history;
  std::filesystem::path job_file, run_dir;
};

struct CaseRecord {
  std::string profile;
  ControllerKind controller = ControllerKind::PC;
  TaskKind task = TaskKind::P2P;
  std::string case_name;             ///< NTNG, TG, NTNG-P, TG-P, PG, PG-P
  Scenario scenario;
  RunSummary summary;
  ThinSeries series;
};

struct ReferenceCurve {
  TaskKind task = TaskKind::P2P;
  std::vector<double> t, x, y, z;
};

struct StudyResult {
  StudyOptions options;
  std::vector<TuningRecord> tunings;
  std::vector<CaseRecord> cases;
  std::vector<ReferenceCurve> references;   ///< T references of both tasks (Fig. 4)
  double wall_s = 0.0;
  bool interrupted = false;
};

/// The case names in table order.
const std::vector<std::string>& study_case_names();

/// Runs (or resumes) the whole study. Throws TuneRefused for a study that cannot start (its
/// output directory holds another run or another study), GainSetError for unreadable shipped
/// gains, TuneError or std::runtime_error when a run or a write fails.
StudyResult run_study(const StudyOptions& o);

/// Writes tables (Markdown, CSV), gains, findings and report.html into o.out.
void write_study_outputs(const StudyResult& r);

}  // namespace quadtune
