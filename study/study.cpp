#include "study/study.hpp"

#include <chrono>
#include <fstream>
#include <sstream>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "tuner/checkpoint.hpp"
#include "tuner/job.hpp"
#include "tuner/run_directory.hpp"
#include "tuner/run_history.hpp"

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
  return std::nullopt;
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

/// The tuning job of one (profile, controller, task), as a job file a user can rerun alone.
std::string job_text(const StudyOptions& o, const std::string& profile, ControllerKind c, TaskKind t,
                     std::uint64_t seed) {
  std::ostringstream os;
  os << "# quadtune reproduce: tuning of " << controller_kind_label(c) << " on " << task_kind_name(t)
     << "-T, " << profile << " profile" << (o.quick ? " (quick budget)" : "") << ".\n"
     << "# Rerun alone with: quadtune tune <this file> --out DIR\n"
     << "name = \"" << job_name(profile, c, t) << "\"\n"
     << "seed = " << seed << "\n\n"
     << "[controller]\nkind = \"" << controller_kind_name(c) << "\"\n"
     << "base_gains = \"../gains/untuned/" << controller_kind_name(c) << ".json\"\n\n"
     << "[task]\nkind = \"" << task_kind_name(t) << "\"\ntraj = \"T\"\nprofile = \"" << profile << "\"\n\n"
     << "[[scenarios]]\nplant = \"nominal\"\n\n"
     << "[optimizer]\nalgorithm = \"csa\"\nnests = " << o.nests << "\npa = " << o.pa << "\n\n"
     << "[budget]\nmax_generations = " << o.effective_generations() << "\n";
  return os.str();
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

}  // namespace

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

  auto status = [&](const std::string& s) {
    if (o.on_status) o.on_status(s);
  };

  const int total = 2 * 4 * 2;
  int index = 0;
  for (const char* profile : kProfiles) {
    for (ControllerKind c : kAllControllerKinds) {
      for (TaskKind t : {TaskKind::P2P, TaskKind::Helix}) {
        ++index;
        const std::string name = job_name(profile, c, t);
        const fs::path job_file = out / "jobs" / (name + ".toml");
        const fs::path run_dir = out / "tuning" / name;
        const std::string text = job_text(o, profile, c, t, o.seed * 1000 + static_cast<std::uint64_t>(index));
        if (!fs::exists(job_file)) write_file_atomically(job_file, text);
        if (read_text(job_file) != text)
          throw TuneRefused(job_file.string() + " differs from what this study would write " +
                            "(another --quick, --seed or version?); use a new --out");
        if (!fs::exists(run_dir / "best.json")) {
          const bool resume = fs::exists(EvaluationLog::checkpoint_file(run_dir));
          char line[200];
          std::snprintf(line, sizeof line, "[%d/%d] %s %s on %s-T (%s profile)", index, total,
                        resume ? "resuming tuning of" : "tuning", controller_kind_label(c).data(),
                        task_kind_name(t).data(), profile);
          status(line);
          const JobSpec job = parse_job_text(text, job_file.string(), job_file.parent_path());
          TuneOptions to;
          to.threads = o.threads;
          to.resume = resume;
          to.out = run_dir;
          to.should_stop = o.should_stop;
          to.on_progress = o.on_progress;
          const TuneResult tr = run_tuning_job(job, text, to);
          if (tr.interrupted) {
            res.interrupted = true;
            res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            return res;
          }
        }
        TuningRecord rec = load_record(run_dir);
        rec.profile = profile;
        rec.controller = c;
        rec.task = t;
        rec.untuned = read_gain_set(out / "gains" / "untuned" / (std::string(controller_kind_name(c)) + ".json"));
        rec.job_file = job_file;
        res.tunings.push_back(std::move(rec));
      }
    }
  }

  // The cases: independent runs, evaluated in parallel and stored by index.
  status("evaluating " + std::to_string(res.tunings.size() * study_case_names().size()) + " cases");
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
  tbb::task_arena arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(size_t{0}, res.cases.size(), [&](size_t i) {
      CaseRecord& cr = res.cases[i];
      const auto& tr = *std::find_if(res.tunings.begin(), res.tunings.end(), [&](const TuningRecord& r) {
        return r.profile == cr.profile && r.controller == cr.controller && r.task == cr.task;
      });
      const GainSet& g = cr.case_name.rfind("NTNG", 0) == 0 ? tr.untuned
                         : cr.case_name.rfind("PG", 0) == 0  ? paper_gains(cr.controller)
                                                             : tr.tuned;
      ThinSink sink(cr.series, 10);
      cr.summary = simulate(cr.scenario, g, &sink);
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
  return res;
}

}  // namespace quadtune
