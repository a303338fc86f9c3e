#include "study/study.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <exception>
#include <mutex>
#include <thread>
#include <fstream>
#include <sstream>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "study/study_jobs.hpp"
#include "study/study_pareto.hpp"
#include "tuner/evaluation/checkpoint.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/jobs/pareto_run.hpp"
#include "tuner/jobs/run_directory.hpp"
#include "tuner/jobs/run_history.hpp"
#include "tuner/optimizers/optimizer_registry.hpp"
#include "tuner/pareto/nsga2.hpp"
#include "tuner/robust/validation.hpp"

namespace quadtune {

namespace fs = std::filesystem;

const std::vector<std::string>& study_case_names() {
  static const std::vector<std::string> names = {"NTNG", "TG", "NTNG-P", "TG-P", "PG", "PG-P"};
  return names;
}

std::optional<std::string> StudyOptions::validate() const {
  if (generations < 1) return "reproduce.generations = " + std::to_string(generations) + ": must be at least 1";
  if (nests < 5) return "reproduce.nests = " + std::to_string(nests) + ": must be at least 5";
  if (!(pa >= 0.0 && pa <= 1.0)) return "reproduce.pa = " + std::to_string(pa) + ": must lie in [0, 1]";
  if (threads < 0) return "reproduce.threads = " + std::to_string(threads) + ": must be >= 0";
  if (seeds < 1) return "reproduce.seeds = " + std::to_string(seeds) + ": must be at least 1";
  if (robust_draws < 1) return "reproduce.robust-draws = " + std::to_string(robust_draws) + ": must be at least 1";
  if (robust_evaluations < 1)
    return "reproduce.robust-evaluations = " + std::to_string(robust_evaluations) + ": must be at least 1";
  if (validation_runs < 1)
    return "reproduce.validation-runs = " + std::to_string(validation_runs) + ": must be at least 1";
  for (const std::string& p : robust_profiles)
    if (p != "paper" && p != "default")
      return "reproduce.robust-profiles = " + p + ": expected paper or default";
  // NSGA-II's default population fits any budget from its smallest up (it is at most
  // max_evaluations / 25): only a budget below that is refused.
  if (pareto && pareto_evaluations < kNsga2MinPopulation)
    return "reproduce.pareto-evaluations = " + std::to_string(pareto_evaluations) +
           ": below NSGA-II's smallest population; expected at least " + std::to_string(kNsga2MinPopulation);
  return std::nullopt;
}

long StudyOptions::effective_pareto_evaluations(ControllerKind c) const {
  if (!quick) return pareto_evaluations;
  // Twice the dimension's population (80 to 120), run as 10 to 15 generations of 8: the
  // population by the budget (nsga2_default_population).
  const long population = nsga2_default_population(static_cast<int>(gain_names(c).size()));
  return std::max(population, std::min(pareto_evaluations, 2 * population));
}

namespace {

const char* kProfiles[] = {"paper", "default"};

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error(p.string() + ": cannot read");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Keeps every `stride`-th grid sample for the plots.
class ThinSink : public SampleSink {
 public:
  ThinSink(ThinSeries& out, long stride) : out_(out), stride_(stride) {}
  void begin(long samples) override {
    const size_t n = static_cast<size_t>(samples / stride_ + 1);
    out_.t.reserve(n);
    out_.L.reserve(n);
    out_.e_pos.reserve(n);
    out_.e_att.reserve(n);
    out_.currents.reserve(n);
  }
  void record(const Sample& s) override {
    if (k_++ % stride_ != 0) return;
    out_.t.push_back(s.t);
    out_.L.push_back(s.L.L);
    out_.e_pos.push_back(s.e_pos);
    out_.e_att.push_back(s.e_att);
    out_.currents.push_back(s.currents);
  }

 private:
  ThinSeries& out_;
  long stride_;
  long k_ = 0;
};

std::string job_name(const std::string& profile, ControllerKind c, TaskKind t) {
  return profile + "-" + std::string(controller_kind_name(c)) + "-" + std::string(task_kind_name(t));
}

// "-s2" for optimizer seed 2 of K; nothing for the first.
std::string repeat_suffix(int repeat) { return repeat > 1 ? "-s" + std::to_string(repeat) : ""; }

// The optimizer seeds: TG of tuning `index` (1..16 in the whole study's order) with repeat k,
// and TG-R alike; the TG-R uncertainty set's seed and its held-out seed (shared by every
// repeat, so every optimizer seed faces the same problem and the same validation).
std::uint64_t tg_seed(const StudyOptions& o, int index, int repeat) {
  return o.seed * 1000 + static_cast<std::uint64_t>(index) + 100000ULL * static_cast<std::uint64_t>(repeat - 1);
}
std::uint64_t tgr_seed(const StudyOptions& o, int index, int repeat) { return tg_seed(o, index, repeat) + 500; }
std::uint64_t draws_seed(const StudyOptions& o, int index) {
  return o.seed * 1000 + 200 + 2 * static_cast<std::uint64_t>(index);
}

/// The tuning job of one (profile, controller, task), as a job file a user can rerun alone
/// (study/study_jobs.hpp).
std::string job_text(const StudyOptions& o, const std::string& profile, ControllerKind c, TaskKind t,
                     const GainSet& untuned, std::uint64_t seed, int repeat = 1) {
  return study_tg_job_text(o, {profile, c, t, job_name(profile, c, t) + repeat_suffix(repeat), seed, repeat, untuned});
}

/// Evaluations of a TG tuning: cuckoo search scores its nests, then two candidates per nest
/// per generation (docs/optimizers.md#cuckoo-search).
long tg_evaluations(const StudyOptions& o) { return o.nests + 2L * o.nests * o.effective_generations(); }

/// TG's job with algorithm = "auto" at TG's evaluation count (TG-A): the same problem, the
/// same start, another optimizer.
std::string auto_job_text(const StudyOptions& o, const std::string& profile, ControllerKind c, TaskKind t,
                          const GainSet& untuned, std::uint64_t seed, int repeat) {
  return study_auto_job_text(
      o, {profile, c, t, job_name(profile, c, t) + "-auto" + repeat_suffix(repeat), seed, repeat, untuned},
      tg_evaluations(o));
}

/// The robust tuning job (TG-R) of one (profile, controller, task); its [validation] seed is
/// the held-out draw every gain set of this controller and task is validated on.
std::string robust_job_text(const StudyOptions& o, const std::string& profile, ControllerKind c,
                            TaskKind t, const GainSet& untuned, int index, int repeat) {
  return study_robust_job_text(o,
                               {profile, c, t, job_name(profile, c, t) + "-robust" + repeat_suffix(repeat),
                                tgr_seed(o, index, repeat), repeat, untuned},
                               draws_seed(o, index));
}

TuningRecord load_record(const fs::path& run_dir) {
  TuningRecord r;
  const nlohmann::json best = read_best_json(run_dir);
  r.tuned = parse_gain_set(best, (run_dir / "best.json").string());
  r.best_cost = best.at("cost").get<double>();
  r.base_cost = best.at("base_cost").get<double>();
  r.evaluations = best.at("evaluations").get<long>();
  r.stop_reason = best.at("stop_reason").get<std::string>();
  for (const HistoryRow& h : read_history(run_dir / "history.csv"))
    r.history.push_back({h.evaluations, h.best});
  r.run_dir = run_dir;
  return r;
}

Scenario case_scenario(const std::string& profile, TaskKind task, const std::string& name,
                       std::uint64_t seed) {
  Scenario s;
  s.task.kind = task;
  apply_profile(s, profile == "paper" ? Profile::Paper : Profile::Default);
  s.task.traj = name.rfind("NT", 0) == 0 ? TrajMode::NT : TrajMode::T;
  s.plant = name.size() > 2 && name.substr(name.size() - 2) == "-P" ? PlantCase::Perturbed : PlantCase::Nominal;
  s.seed = seed;
  return s;
}

template <class T>
bool selected(const std::vector<T>& subset, const T& x) {
  return subset.empty() || std::find(subset.begin(), subset.end(), x) != subset.end();
}

/// One (profile, controller, task) of the study, at its place in the whole study's order.
struct StudySlot {
  std::string profile;
  ControllerKind controller;
  TaskKind task;
  int index;  ///< 1..16 in the whole study
};

std::vector<StudySlot> study_slots(const StudyOptions& o) {
  std::vector<StudySlot> out;
  int index = 0;
  for (const char* profile : kProfiles)
    for (ControllerKind c : kAllControllerKinds)
      for (TaskKind t : {TaskKind::P2P, TaskKind::Helix}) {
        ++index;
        if (selected(o.profiles, std::string(profile)) && selected(o.controllers, c) && selected(o.tasks, t))
          out.push_back({profile, c, t, index});
      }
  return out;
}

/// The --pareto part's slots: every selected controller and task of the paper profile (the
/// reproduction proper) at its place in the whole study, whatever `profiles` selects, so that
/// its robust set is TG-R's of the paper profile.
std::vector<StudySlot> pareto_slots(const StudyOptions& o) {
  std::vector<StudySlot> out;
  int index = 0;
  for (ControllerKind c : kAllControllerKinds)
    for (TaskKind t : {TaskKind::P2P, TaskKind::Helix}) {
      ++index;
      if (selected(o.controllers, c) && selected(o.tasks, t)) out.push_back({"paper", c, t, index});
    }
  return out;
}

/// The Pareto jobs' seeds: apart from every other tuning's (TG's are seed * 1000 + 1..16, TG-R's
/// + 500, the draws' + 200..232), one per slot and plant.
std::uint64_t pareto_seed(const StudyOptions& o, int index, bool robust) {
  return o.seed * 1000 + 700 + 2 * static_cast<std::uint64_t>(index) + (robust ? 1 : 0);
}

/// Writes (or checks) a job file; throws TuneRefused when a different one is there.
void ensure_job_file(const fs::path& job_file, const std::string& text) {
  if (!fs::exists(job_file)) write_file_atomically(job_file, text);
  if (read_text(job_file) != text)
    throw TuneRefused(job_file.string() + " differs from what this study would write " +
                      "(another --quick, --seed, budget or version?); use a new --out");
}

/// How the study runs one of its jobs into `run_dir`.
TuneOptions study_tune_options(const StudyOptions& o, const fs::path& run_dir, bool resume) {
  TuneOptions to;
  to.threads = o.threads;
  to.resume = resume;
  to.out = run_dir;
  to.should_stop = o.should_stop;
  to.on_progress = o.on_progress;
  to.backend = o.backend;
  to.validation_executor = o.validation_executor;
  return to;
}

/// Runs (or resumes) one tuning whose job file is written, unless it has finished; false when
/// it was interrupted.
bool run_unfinished(const StudyOptions& o, const fs::path& job_file, const std::string& text,
                    const fs::path& run_dir, const std::string& what) {
  if (fs::exists(run_dir / "best.json")) return true;
  const bool resume = fs::exists(EvaluationLog::checkpoint_file(run_dir));
  if (o.on_status) o.on_status((resume ? "resuming " : "") + what);
  const JobSpec job = parse_job_text(text, job_file.string(), job_file.parent_path());
  return !run_tuning_job(job, text, study_tune_options(o, run_dir, resume)).interrupted;
}

/// Runs (or resumes, or reads back) one tuning; false when it was interrupted.
bool run_or_load(const StudyOptions& o, const fs::path& job_file, const std::string& text,
                 const fs::path& run_dir, const std::string& what, TuningRecord& rec) {
  ensure_job_file(job_file, text);
  if (!run_unfinished(o, job_file, text, run_dir, what)) return false;
  const std::string profile = rec.profile, set = rec.gain_set;
  const ControllerKind c = rec.controller;
  const TaskKind t = rec.task;
  const int repeat = rec.repeat;
  rec = load_record(run_dir);
  rec.profile = profile;
  rec.gain_set = set;
  rec.controller = c;
  rec.task = t;
  rec.repeat = repeat;
  rec.job_file = job_file;
  return true;
}

/// One tuning of the study: its job file and text, its run folder, its status line.
struct TuningJob {
  fs::path job_file;
  std::string text;
  fs::path run_dir;
  std::string label;
};

/// The tunings not yet finished, as many at once as the study has threads, each on one thread.
/// A tuning's batch is often smaller than two lane batches (auto's line and polish, 8 points:
/// one batch of lanes), so on T threads one tuning at a time leaves cores idle; T tunings side
/// by side keep them busy. Their results are those of one tuning at a time, as a run does not
/// depend on its thread count. Not with a back-end of its own (MPI: its ranks serve one job at
/// a time) nor on one thread: then run_or_load runs each in turn. False when interrupted
/// (the finished ones are kept, the others resume from their checkpoints).
bool run_side_by_side(const StudyOptions& o, const std::vector<const TuningJob*>& all) {
  const unsigned threads = o.threads > 0 ? static_cast<unsigned>(o.threads) : std::max(1u, std::thread::hardware_concurrency());
  if (threads < 2 || o.backend) return true;
  std::vector<const TuningJob*> todo;
  for (const TuningJob* t : all)
    if (!fs::exists(t->run_dir / "best.json")) todo.push_back(t);
  if (todo.size() < 2) return true;
  for (const TuningJob* t : todo) ensure_job_file(t->job_file, t->text);
  // Longest first (Graham's rule): a long tuning started last would run alone at the end with
  // the other core idle. The cost of a tuning is its simulations, evaluations x cases; the
  // order changes only when each starts, not what it computes.
  std::vector<std::pair<long, const TuningJob*>> by_cost;
  for (const TuningJob* t : todo) {
    long cost = 0;
    try {
      const JobSpec job = parse_job_text(t->text, t->job_file.string(), t->job_file.parent_path());
      cost = planned_evaluations(job.algorithm, job.optimizer, job.budget) *
             static_cast<long>(job.scenarios.size()) * static_cast<long>(std::max<std::size_t>(1, job.uncertainty.samples));
    } catch (const std::exception&) {
      // Left where it is: its run reports what is wrong with it.
    }
    by_cost.emplace_back(cost, t);
  }
  std::stable_sort(by_cost.begin(), by_cost.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (std::size_t i = 0; i < todo.size(); ++i) todo[i] = by_cost[i].second;

  std::mutex lock;  // the callbacks are the caller's, written for one thread
  StudyOptions one = o;
  one.threads = 1;
  if (o.on_progress)
    one.on_progress = [&](const TuneProgress& p) {
      std::lock_guard<std::mutex> g(lock);
      o.on_progress(p);
    };
  if (o.on_status)
    one.on_status = [&](const std::string& line) {
      std::lock_guard<std::mutex> g(lock);
      o.on_status(line);
    };
  std::atomic<bool> stop{false};
  one.should_stop = [&] {
    if (stop) return true;
    if (!o.should_stop) return false;
    std::lock_guard<std::mutex> g(lock);
    return o.should_stop();
  };
  std::atomic<std::size_t> next{0};
  std::exception_ptr failure;
  auto work = [&] {
    for (std::size_t i; !stop && (i = next++) < todo.size();) {
      const TuningJob& t = *todo[i];
      try {
        if (!run_unfinished(one, t.job_file, t.text, t.run_dir, t.label)) stop = true;
      } catch (...) {
        std::lock_guard<std::mutex> g(lock);
        if (!failure) failure = std::current_exception();
        stop = true;
      }
    }
  };
  std::vector<std::thread> workers;
  for (unsigned w = 0; w < std::min<std::size_t>(threads, todo.size()); ++w) workers.emplace_back(work);
  for (std::thread& w : workers) w.join();
  if (failure) std::rethrow_exception(failure);
  return !stop;
}

ValidationRecord read_validation_record(const fs::path& dir) {
  const ValidationSummary summary = read_validation_summary(dir / "validation.json");
  const ValidationFigures& f = summary.verdict.gains;
  ValidationRecord v;
  v.runs = f.runs;
  v.failures = f.failures;
  v.completed = f.completed;
  v.failure_upper_95 = f.failure_upper_95;
  v.median_L = f.median_L;
  v.worst_L = f.worst_L;
  v.infeasible_fraction = f.infeasible_fraction;
  v.seed = summary.seed;
  v.dir = dir;
  return v;
}

std::string lower(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

/// Adds this session (res.wall_s) to DIR/sessions.json, which a resumed study keeps, and
/// sets the study's totals from it: a study resumed over several sessions reports the time of
/// them all, not of the last.
void account_session(const fs::path& out, StudyResult& res) {
  const fs::path file = out / "sessions.json";
  nlohmann::json sessions = nlohmann::json::array();
  if (fs::exists(file)) {
    try {
      sessions = nlohmann::json::parse(read_text(file)).at("sessions");
    } catch (const std::exception& e) {
      throw std::runtime_error(file.string() + ": unreadable (" + e.what() +
                               "); remove it to count the study's time from this session on");
    }
  }
  sessions.push_back({{"wall_s", res.wall_s}, {"interrupted", res.interrupted}});
  write_file_atomically(file, nlohmann::json{{"sessions", sessions}}.dump(1) + "\n");
  res.sessions = static_cast<int>(sessions.size());
  res.total_wall_s = 0.0;
  for (const auto& x : sessions) res.total_wall_s += x.at("wall_s").get<double>();
}

}  // namespace

const std::vector<std::string>& study_validation_sets() {
  static const std::vector<std::string> names = {"untuned", "TG", "TG-R", "PG"};
  return names;
}

StudyResult run_study(const StudyOptions& o) {
  if (auto e = o.validate()) throw std::runtime_error(*e);
  const auto t0 = std::chrono::steady_clock::now();
  StudyResult res;
  res.options = o;
  const fs::path& out = o.out;
  if (!o.resume && fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out)))
    throw TuneRefused("output directory " + out.string() +
                      " already exists; continue it with --resume or choose another with --out");
  fs::create_directories(out / "jobs");
  fs::create_directories(out / "gains" / "untuned");
  fs::create_directories(out / "tuning");

  // The untuned gains travel with the study, so its job files stay valid where it is copied.
  for (ControllerKind c : kAllControllerKinds) {
    const std::string file = std::string(controller_kind_name(c)) + ".json";
    const fs::path dst = out / "gains" / "untuned" / file;
    const GainSet g = read_gain_set(o.data_dir / "gains" / "untuned" / file);
    if (!fs::exists(dst)) write_file_atomically(dst, to_json(g).dump(2) + "\n");
  }
  auto untuned_of = [&](ControllerKind c) {
    return read_gain_set(out / "gains" / "untuned" / (std::string(controller_kind_name(c)) + ".json"));
  };
  auto stopped = [&] {
    res.interrupted = true;
    res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    account_session(out, res);
    return res;
  };

  const std::vector<StudySlot> slots = study_slots(o);
  auto robust_slot = [&](const StudySlot& s) {
    return o.robust && std::find(o.robust_profiles.begin(), o.robust_profiles.end(), s.profile) !=
                           o.robust_profiles.end();
  };
  int total = 0;
  for (const StudySlot& s : slots) total += o.seeds * (1 + (robust_slot(s) ? 1 : 0) + (o.compare_auto ? 1 : 0));
  int step = 0;
  auto what = [&](const char* kind, const StudySlot& s, int repeat) {
    char line[240];
    std::snprintf(line, sizeof line, "[%d/%d] %s %s on %s-T (%s profile%s)", ++step, total, kind,
                  controller_kind_label(s.controller).data(), task_kind_name(s.task).data(),
                  s.profile.c_str(),
                  repeat > 1 ? (", optimizer seed " + std::to_string(repeat)).c_str() : "");
    return std::string(line);
  };

  // The study's tunings in their order: TG with the first seed (the study as it always was),
  // its repeats, TG-A, TG-R. Each job's text is a function of the options alone.
  struct Tuning {
    const StudySlot* slot;
    int repeat;
    std::string set;
    std::vector<TuningRecord>* into;
    TuningJob job;
  };
  std::vector<Tuning> tunings;
  auto add = [&](const StudySlot& s, int repeat, const std::string& set, const std::string& suffix,
                 std::string text, const char* kind, std::vector<TuningRecord>& into) {
    const std::string name = job_name(s.profile, s.controller, s.task) + suffix + repeat_suffix(repeat);
    tunings.push_back({&s, repeat, set, &into,
                       {out / "jobs" / (name + ".toml"), std::move(text), out / "tuning" / name, what(kind, s, repeat)}});
  };
  for (int repeat = 1; repeat <= o.seeds; ++repeat)
    for (const StudySlot& s : slots)
      add(s, repeat, "TG", "",
          job_text(o, s.profile, s.controller, s.task, untuned_of(s.controller), tg_seed(o, s.index, repeat), repeat),
          "tuning", repeat == 1 ? res.tunings : res.repeats);
  for (int repeat = 1; repeat <= o.seeds && o.compare_auto; ++repeat)
    for (const StudySlot& s : slots)
      add(s, repeat, "TG-A", "-auto",
          auto_job_text(o, s.profile, s.controller, s.task, untuned_of(s.controller), tg_seed(o, s.index, repeat), repeat),
          "tuning by auto (TG-A) of", res.auto_tunings);
  for (int repeat = 1; repeat <= o.seeds; ++repeat)
    for (const StudySlot& s : slots)
      if (robust_slot(s))
        add(s, repeat, "TG-R", "-robust", robust_job_text(o, s.profile, s.controller, s.task, untuned_of(s.controller), s.index, repeat),
            "robust tuning (TG-R) of", res.robust);
  std::vector<const TuningJob*> jobs;
  for (const Tuning& t : tunings) jobs.push_back(&t.job);
  if (!run_side_by_side(o, jobs)) return stopped();
  // Then each is read back (or, on one thread, run here) and recorded in order.
  for (const Tuning& t : tunings) {
    TuningRecord rec;
    rec.profile = t.slot->profile;
    rec.gain_set = t.set;
    rec.controller = t.slot->controller;
    rec.task = t.slot->task;
    rec.repeat = t.repeat;
    if (!run_or_load(o, t.job.job_file, t.job.text, t.job.run_dir, t.job.label, rec)) return stopped();
    rec.untuned = untuned_of(t.slot->controller);
    t.into->push_back(std::move(rec));
  }

  // The held-out validations: every gain set of a controller and task on the same draw (the
  // robust job's [validation] seed), each written to its folder and read back from it.
  const long runs = o.effective_validation_runs();
  int validations = 0, done = 0;
  for (const StudySlot& s : slots)
    if (robust_slot(s)) validations += 2 + 2 * o.seeds;
  for (const StudySlot& s : slots) {
    if (!robust_slot(s)) continue;
    const std::string name = job_name(s.profile, s.controller, s.task);
    const fs::path job_file = out / "jobs" / (name + "-robust.toml");
    const std::string job_text_read = read_text(job_file);
    const JobSpec job = parse_job_text(job_text_read, job_file.string(), job_file.parent_path());
    const std::string ctrl(controller_kind_name(s.controller));
    const fs::path published = out / "gains" / "published" / (ctrl + ".json");
    if (!fs::exists(published)) {
      fs::create_directories(published.parent_path());
      write_file_atomically(published, to_json(paper_gains(s.controller)).dump(2) + "\n");
    }
    struct Pending {
      std::string set;
      int repeat;
      GainSet gains;
      fs::path gains_file;
    };
    std::vector<Pending> sets;
    sets.push_back({"untuned", 1, untuned_of(s.controller), out / "gains" / "untuned" / (ctrl + ".json")});
    auto add_tuned = [&](const std::vector<TuningRecord>& recs) {
      for (const TuningRecord& t : recs)
        if (t.profile == s.profile && t.controller == s.controller && t.task == s.task)
          sets.push_back({t.gain_set, t.repeat, t.tuned, t.run_dir / "best.json"});
    };
    add_tuned(res.tunings);
    add_tuned(res.repeats);
    add_tuned(res.robust);
    sets.push_back({"PG", 1, paper_gains(s.controller), published});
    for (const Pending& p : sets) {
      const fs::path dir = out / "validation" / name / (lower(p.set) + repeat_suffix(p.repeat));
      nlohmann::json inputs;
      // What the validation depends on, independent of where the study folder is.
      inputs["job_file"] = (fs::path("jobs") / job_file.filename()).string();
      inputs["job"] = job_text_read;
      inputs["controller"] = ctrl;
      inputs["gains"] = to_json(p.gains)["gains"];  // the values, not where they came from
      inputs["runs"] = runs;
      inputs["seed"] = validation_seed(job);
      const std::string inputs_text = inputs.dump(2) + "\n";
      const fs::path inputs_file = dir / "inputs.json";
      if (fs::exists(inputs_file) && read_text(inputs_file) != inputs_text)
        throw TuneRefused(inputs_file.string() + " differs from what this study would validate " +
                          "(another --quick, --seed, budget or version?); use a new --out");
      ++done;
      if (!(fs::exists(inputs_file) && fs::exists(dir / "validation.json") &&
            fs::exists(dir / "validation.html"))) {
        if (o.should_stop && o.should_stop()) return stopped();
        if (o.on_status)
          o.on_status("[" + std::to_string(done) + "/" + std::to_string(validations) +
                      "] validating " + p.set + repeat_suffix(p.repeat) + " of " + name + " on " +
                      std::to_string(runs) + " held-out runs");
        ValidationRunOptions vo;
        vo.runs = static_cast<std::size_t>(runs);
        vo.threads = o.threads;
        vo.gains_file = p.gains_file.string();
        vo.executor = o.validation_executor;
        // The study counts what its findings define as a failure, a flight that did not end
        // (docs/reproduce.md#robustness); the fragility table shows the infeasible fraction
        // beside it, so the limits of `validate` and `tune` stay off here.
        vo.limits = ValidationLimits{1.0, false, {}};
        if (vo.executor) vo.executor->begin_job(job, job_text_read);
        const ValidationResult vr = validate_gains(job, p.gains, vo);
        fs::create_directories(dir);
        write_file_atomically(inputs_file, inputs_text);
        write_validation(dir, vr);
      }
      ValidationRecord v = read_validation_record(dir);
      v.profile = s.profile;
      v.controller = s.controller;
      v.task = s.task;
      v.gain_set = p.set;
      v.repeat = p.repeat;
      res.validations.push_back(std::move(v));
    }
  }

  // The fronts: one Pareto job per slot and plant, run (or resumed by replay, or read back from
  // its finished folder) like the tunings.
  if (o.pareto) {
    const auto tp = std::chrono::steady_clock::now();
    const std::vector<StudySlot> pslots = pareto_slots(o);
    const int ptotal = 2 * static_cast<int>(pslots.size());
    int pstep = 0;
    for (const StudySlot& s : pslots)
      for (const bool robust : {false, true}) {
        const std::string plant = robust ? "robust" : "nominal";
        const std::string name = pareto_run_name(s.controller, s.task, plant);
        const fs::path job_file = out / "jobs" / ("pareto-" + name + ".toml");
        const fs::path run_dir = out / "pareto" / name;
        const std::string text = study_pareto_job_text(
            o, {s.profile, s.controller, s.task, "pareto-" + name, pareto_seed(o, s.index, robust), 1, untuned_of(s.controller)},
            robust, draws_seed(o, s.index), o.effective_pareto_evaluations(s.controller));
        ensure_job_file(job_file, text);
        ++pstep;
        if (!fs::exists(run_dir / "best.json")) {
          const bool resume = fs::exists(EvaluationLog::checkpoint_file(run_dir));
          if (o.on_status)
            o.on_status(std::string(resume ? "resuming " : "") + "[pareto " + std::to_string(pstep) + "/" +
                        std::to_string(ptotal) + "] front of " + std::string(controller_kind_label(s.controller)) +
                        " on " + std::string(task_kind_name(s.task)) + "-T, " + (robust ? "robust set" : "nominal plant") + " (" +
                        std::to_string(o.effective_pareto_evaluations(s.controller)) + " evaluations)");
          const JobSpec job = parse_job_text(text, job_file.string(), job_file.parent_path());
          fs::create_directories(run_dir.parent_path());
          const ParetoTuneResult pr = run_pareto_job(job, text, study_tune_options(o, run_dir, resume));
          if (pr.interrupted) {
            res.pareto_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tp).count();
            return stopped();
          }
        }
        ParetoFrontRecord rec = read_pareto_front(run_dir);
        rec.controller = s.controller;
        rec.task = s.task;
        rec.plant = plant;
        rec.job_file = job_file;
        res.pareto.push_back(std::move(rec));
      }
    res.pareto_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tp).count();
  }

  // The cases: independent runs, evaluated in parallel and stored by index.
  if (o.on_status)
    o.on_status("evaluating " + std::to_string(res.tunings.size() * study_case_names().size() +
                                               2 * res.repeats.size()) + " cases");
  for (const TuningRecord& tr : res.tunings) {
    for (const std::string& cn : study_case_names()) {
      CaseRecord cr;
      cr.profile = tr.profile;
      cr.controller = tr.controller;
      cr.task = tr.task;
      cr.case_name = cn;
      cr.scenario = case_scenario(tr.profile, tr.task, cn, o.seed);
      res.cases.push_back(std::move(cr));
    }
  }
  for (const TuningRecord& tr : res.repeats)
    for (const char* cn : {"TG", "TG-P"}) {
      CaseRecord cr;
      cr.profile = tr.profile;
      cr.controller = tr.controller;
      cr.task = tr.task;
      cr.case_name = cn;
      cr.repeat = tr.repeat;
      cr.scenario = case_scenario(tr.profile, tr.task, cn, o.seed);
      res.repeat_cases.push_back(std::move(cr));
    }
  std::vector<std::pair<CaseRecord*, GainSet>> work;
  for (auto* list : {&res.cases, &res.repeat_cases})
    for (CaseRecord& cr : *list) {
      const auto& tunings = cr.repeat > 1 ? res.repeats : res.tunings;
      const auto& tr = *std::find_if(tunings.begin(), tunings.end(), [&](const TuningRecord& r) {
        return r.profile == cr.profile && r.controller == cr.controller && r.task == cr.task &&
               r.repeat == cr.repeat;
      });
      work.emplace_back(&cr, cr.case_name.rfind("NTNG", 0) == 0 ? tr.untuned
                             : cr.case_name.rfind("PG", 0) == 0  ? paper_gains(cr.controller)
                                                                 : tr.tuned);
    }
  tbb::task_arena arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(size_t{0}, work.size(), [&](size_t i) {
      CaseRecord& cr = *work[i].first;
      ThinSink sink(cr.series, 10);
      cr.summary = simulate(cr.scenario, work[i].second, &sink);
    });
  });

  for (TaskKind t : {TaskKind::P2P, TaskKind::Helix}) {
    TaskOptions to;
    to.kind = t;
    to.traj = TrajMode::T;
    const TaskReference ref(to);
    ReferenceCurve rc;
    rc.task = t;
    for (long k = 0; k * 0.05 <= ref.duration() + 1e-9; ++k) {
      const Reference r = ref.at(k * 0.05);
      rc.t.push_back(k * 0.05);
      rc.x.push_back(r.pos[0]);
      rc.y.push_back(r.pos[1]);
      rc.z.push_back(r.pos[2]);
    }
    res.references.push_back(std::move(rc));
  }
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  account_session(out, res);
  return res;
}

}  // namespace quadtune
