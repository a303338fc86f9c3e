#include "study/study_index.hpp"
#include "study/study_text.hpp"

#include <algorithm>

namespace quadtune {
namespace {

using namespace study_text;


// `seen` reordered so that the names of `preferred` come first, in that order.
std::vector<std::string> ordered(const std::vector<std::string>& seen,
                                 const std::vector<std::string>& preferred) {
  std::vector<std::string> out;
  for (const auto& p : preferred)
    if (std::find(seen.begin(), seen.end(), p) != seen.end()) out.push_back(p);
  for (const auto& s : seen) add_unique(out, s);
  return out;
}

}  // namespace

StudyIndex::StudyIndex(const StudyResult& r) : r_(r) {
  std::vector<std::string> profiles, cases;
  std::vector<TaskKind> tasks;
  std::vector<ControllerKind> controllers;
  auto see = [&](const std::string& profile, ControllerKind c, TaskKind t) {
    add_unique(profiles, profile);
    add_unique(tasks, t);
    add_unique(controllers, c);
  };
  for (const auto& t : r.tunings) see(t.profile, t.controller, t.task);
  for (const auto& c : r.cases) {
    see(c.profile, c.controller, c.task);
    add_unique(cases, c.case_name);
  }
  profiles_ = ordered(profiles, {"paper", "default"});
  cases_ = ordered(cases, study_case_names());
  for (TaskKind t : {TaskKind::P2P, TaskKind::Helix})
    if (std::find(tasks.begin(), tasks.end(), t) != tasks.end()) tasks_.push_back(t);
  for (ControllerKind c : kAllControllerKinds)
    if (std::find(controllers.begin(), controllers.end(), c) != controllers.end())
      controllers_.push_back(c);
}

const CaseRecord* StudyIndex::find(std::string_view profile, ControllerKind controller,
                                   TaskKind task, std::string_view case_name) const {
  for (const auto& c : r_.cases)
    if (c.profile == profile && c.controller == controller && c.task == task &&
        c.case_name == case_name)
      return &c;
  return nullptr;
}

const TuningRecord* StudyIndex::tuning(std::string_view profile, ControllerKind controller,
                                       TaskKind task) const {
  for (const auto& t : r_.tunings)
    if (t.profile == profile && t.controller == controller && t.task == task) return &t;
  return nullptr;
}

const ReferenceCurve* StudyIndex::reference(TaskKind task) const {
  for (const auto& c : r_.references)
    if (c.task == task) return &c;
  return nullptr;
}

const std::vector<std::string>& paper_table_cases() {
  static const std::vector<std::string> names = {"NTNG", "TG", "NTNG-P", "TG-P"};
  return names;
}

double position_error_norm(const RunSummary& s) { return s.rms_pos.norm(); }
double attitude_error_norm(const RunSummary& s) { return s.rms_att.norm(); }

double max_feasible_current(const QuadParams& p) {
  return (p.d * p.w_max * p.w_max + p.c_v * p.w_max) / p.k_m;
}

}  // namespace quadtune
