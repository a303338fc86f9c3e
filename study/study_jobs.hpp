#pragma once
// The study's tuning jobs as job files a user can rerun alone (DIR/jobs/*.toml): TG, the
// paper's method; TG-A, TG's job by `auto`; TG-R, the robust tuning; with --pareto, the fronts'
// Pareto jobs on TG's and TG-R's problems (docs/reproduce.md). Each
// is a JobSpec built here and written by the job writer (tuner/jobs/job_writer.hpp), with a
// comment on top that says what it is; the names and seeds are the study's (study/study.cpp).
#include <cstdint>
#include <string>

#include "core/controllers/controller_kind.hpp"
#include "core/gain_set.hpp"
#include "study/study.hpp"
#include "trajgen/task.hpp"

namespace quadtune {

/// Which of the study's tunings a job file is.
struct StudyJob {
  std::string profile;            ///< "paper" | "default"
  ControllerKind controller = ControllerKind::PC;
  TaskKind task = TaskKind::P2P;
  std::string name;               ///< "paper-pc-p2p", "paper-pc-p2p-robust-s2"
  std::uint64_t seed = 1;         ///< the optimizer's
  int repeat = 1;                 ///< optimizer seed k of StudyOptions::seeds
  GainSet untuned;                ///< the base gains, DIR/gains/untuned/<controller>.json
};

/// TG: cuckoo search (StudyOptions' nests and pa, effective_generations()) on the nominal
/// plant and the T reference of the profile, from the untuned gains; no validation (the study
/// validates every gain set itself).
[[nodiscard]] std::string study_tg_job_text(const StudyOptions& o, const StudyJob& job);

/// TG-A: TG's job with algorithm = "auto" for `evaluations` (TG's count): the same problem,
/// the same start, another optimizer.
[[nodiscard]] std::string study_auto_job_text(const StudyOptions& o, const StudyJob& job, long evaluations);

/// TG-R: the paper's perturbed scenario (drag, gyroscopic torque, sensor noise) crossed with
/// robust_draws draws of the true vehicle and a constant wind from `draws_seed`, whose mass and
/// inertia range (+-25 %) contains the paper's x1.2; CVaR of the worst quarter; for PC,
/// Theorem 1 at the drawn masses. Its [validation] seed, draws_seed + 1, is the held-out draw
/// every gain set of this controller and task is validated on (by the study, not the job).
[[nodiscard]] std::string study_robust_job_text(const StudyOptions& o, const StudyJob& job,
                                                std::uint64_t draws_seed);

/// The --pareto part's job (docs/reproduce.md#the-powertracking-fronts): TG's problem (nominal
/// plant, `robust` false) or TG-R's (its uncertainty set from `draws_seed`, its CVaR, Theorem 1
/// for PC as a constraint), with objectives tracking and the above-hover electrical power
/// ([cost] electrical = "above_hover") instead of L, NSGA-II with its default population for
/// `evaluations`; no validation.
[[nodiscard]] std::string study_pareto_job_text(const StudyOptions& o, const StudyJob& job, bool robust,
                                                std::uint64_t draws_seed, long evaluations);

}  // namespace quadtune
