#pragma once
// Lookups into a StudyResult for the output side (tables, findings, figures): the records of
// one (profile, controller, task, case), and the profiles, tasks, controllers and cases that
// the result holds, in the order the paper's tables use.
//
// Orders: profiles "paper" (the reproduction proper) then "default", then any other in the
// order first seen; tasks p2p, helix; controllers PC, WC, MC, SC; cases as
// study_case_names(), then any other in the order first seen. Only what the result holds is
// listed, so an interrupted or partial study still gives consistent tables.
#include <string>
#include <string_view>
#include <vector>

#include "study/study.hpp"

namespace quadtune {

class StudyIndex {
 public:
  /// Keeps a reference: `r` must outlive the index.
  explicit StudyIndex(const StudyResult& r);

  const StudyResult& result() const { return r_; }

  /// nullptr when the study holds no such record.
  const CaseRecord* find(std::string_view profile, ControllerKind controller, TaskKind task,
                         std::string_view case_name) const;
  const TuningRecord* tuning(std::string_view profile, ControllerKind controller,
                             TaskKind task) const;
  const ReferenceCurve* reference(TaskKind task) const;

  const std::vector<std::string>& profiles() const { return profiles_; }
  const std::vector<TaskKind>& tasks() const { return tasks_; }
  const std::vector<ControllerKind>& controllers() const { return controllers_; }
  const std::vector<std::string>& cases() const { return cases_; }

 private:
  const StudyResult& r_;
  std::vector<std::string> profiles_;
  std::vector<TaskKind> tasks_;
  std::vector<ControllerKind> controllers_;
  std::vector<std::string> cases_;
};

/// The four cases of the paper's tables (the paper's claims are about these); PG and PG-P,
/// the paper's own gains in this model, are reported beside them.
const std::vector<std::string>& paper_table_cases();

/// ||(e_x, e_y, e_z)||: the RMS position error norm [m].
double position_error_norm(const RunSummary& s);
/// ||(e_phi, e_theta, e_psi)||: the RMS attitude error norm [rad].
double attitude_error_norm(const RunSummary& s);

/// The current a motor draws at the speed limit, i(w_max) = (d w_max^2 + c_v w_max) / k_m [A]
/// (docs/model.md#rotors-motors-disturbances): the largest current a feasible command asks for.
double max_feasible_current(const QuadParams& p);

}  // namespace quadtune
